#pragma once
// One finished trial of a campaign, as its file DIR/trials/seed-S.json holds it: the trial's
// summary, what it cost, and the campaign (configuration and build) it belongs to. A trial's file
// is written atomically once the trial and its pictures are done, so a file that exists is a
// finished trial and a killed campaign resumes by running the seeds that have none.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sleipnir/eval/campaign_manifest.hpp"

namespace sleipnir::eval {

struct TrialRecord {
  std::uint32_t seed = 0;
  nlohmann::json summary = nlohmann::json::object();  // SiteVisitSummary::to_json()
  double wall_s = 0.0;  // wall-clock time the trial took
  double cpu_s = 0.0;   // CPU time of the thread that ran it (user + system)
  std::string host;     // the machine that ran it
  std::string config_id, build;  // the campaign's (CampaignIdentity)
  std::filesystem::path file;    // where it was read from ("" for one not read)

  bool succeeded() const { return summary.value("succeeded", false); }
  nlohmann::json to_json() const;
  /// Refuses text that is not a whole trial record (truncated, not JSON, a field missing or of
  /// the wrong type), naming `source`.
  static TrialRecord parse(const std::string& text, const std::string& source);
};

/// DIR/trials: the trial files and each trial's pictures.
std::filesystem::path trials_dir(const std::filesystem::path& dir);
/// DIR/trials/seed-S.json.
std::filesystem::path trial_file(const std::filesystem::path& dir, std::uint32_t seed);
/// The seed of a trial file's name ("seed-17.json": 17), nullopt for any other name.
std::optional<std::uint32_t> trial_file_seed(const std::filesystem::path& path);

/// Writes the record to trial_file(dir, record.seed) atomically.
void write_trial_record(const std::filesystem::path& dir, const TrialRecord& record);
/// Reads a trial file and checks that it is a trial of `manifest`'s campaign: its seed (in the
/// file and its name) inside the seeds, the same configuration and the same build; anything else
/// is refused (core::InputError naming the file and what differs).
TrialRecord read_trial_record(const std::filesystem::path& file, const CampaignManifest& manifest);

}  // namespace sleipnir::eval
