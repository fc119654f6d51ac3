#pragma once
// A campaign of site-visit trials in a folder: seeds first, first + 1, ... (SeedRange), of which
// a shard runs its share (Shard) across threads. The same seed is always the same trial. Each
// trial's pictures and then its file (trial_record.hpp) are written as it finishes, so a campaign
// that is killed resumes where it stopped: a seed whose file exists is never run again. Progress
// goes to a callback and to a JSON file in the folder that a cluster's user can watch.
//
//   DIR/campaign.json                      the manifest (campaign_manifest.hpp)
//   DIR/trials/seed-S.json                 each finished trial
//   DIR/trials/{track,depth,polar,faults}_S.png   its pictures
//   DIR/progress.json (or progress-shard-K-of-M.json)   done, failed, rate, time left

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/eval/campaign_manifest.hpp"
#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"

namespace sleipnir::eval {

struct CampaignOptions {
  Shard shard;                    // this process's share of manifest.seeds
  int jobs = 0;                   // threads; 0: one per core
  std::filesystem::path dir;      // the campaign's folder (shards may share it)
  bool transposed_camera = true;  // the mirror box's views (pictures turn them upright)
};

/// Where a shard stands; also the content of its progress file.
struct CampaignProgress {
  std::string shard = "0/1";
  int trials = 0;   // the shard's share of the campaign
  int done = 0;     // finished, those found finished at the start included
  int resumed = 0;  // found finished at the start (not run again)
  int failed = 0;   // finished trials that did not succeed
  int running = 0;
  double elapsed_s = 0.0;   // since this run started
  double rate_per_h = 0.0;  // trials this run finished per hour
  double eta_s = -1.0;      // time left at that rate; < 0 until one trial finished
  std::string state = "running";  // "running", "finished", "interrupted", "failed"
  std::vector<std::uint32_t> failed_seeds;

  nlohmann::json to_json() const;
};

/// Called at the start and as each trial finishes (under a lock: one call at a time).
using CampaignProgressFn = std::function<void(const CampaignProgress&)>;

struct CampaignRun {
  CampaignProgress progress;  // the last state
  bool interrupted = false;   // `stop` ended it before every trial of the share was done
  double process_cpu_s = 0.0;  // the process's CPU time over the run (every thread)
};

/// The progress file of `shard` in `dir`: progress.json for a campaign of one shard,
/// progress-shard-K-of-M.json otherwise (shards may share a folder).
std::filesystem::path progress_file(const std::filesystem::path& dir, const Shard& shard);

/// Creates `dir` (and dir/trials) for `manifest`, writing the manifest there; refuses a folder
/// that holds another campaign, or another program's report (core::InputError naming the file).
void open_campaign_dir(const std::filesystem::path& dir, const CampaignManifest& manifest);

/// Runs the shard's trials that have no file yet in `campaign.dir` (opened with
/// open_campaign_dir). A finished trial's file that is broken or of another campaign is refused
/// (core::InputError naming it) before anything runs. When `stop` becomes true no trial starts,
/// running trials end at their next control cycle without a file, and the call returns with
/// `interrupted`. A trial that throws stops the campaign: the first error is rethrown once the
/// running trials end. `clock` times the run (rate, time left).
CampaignRun run_campaign(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                         const SiteVisitOptions& options, const CampaignManifest& manifest, const CampaignOptions& campaign,
                         const core::Clock& clock, const std::atomic<bool>* stop = nullptr,
                         const CampaignProgressFn& progress = {});

}  // namespace sleipnir::eval
