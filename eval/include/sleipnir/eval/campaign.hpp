#pragma once
// A campaign of site-visit trials: seeds first_seed, first_seed + 1, ... run across threads, each
// trial's pictures written as it finishes. The same seed is always the same trial.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"

namespace sleipnir::eval {

struct CampaignOptions {
  std::uint32_t first_seed = 1;
  int trials = 1;
  int jobs = 0;                      // threads; 0: one per core
  std::filesystem::path pictures;    // each trial's pictures go here ("": none)
  bool transposed_camera = true;     // the mirror box's views (pictures turn them upright)
};

/// Called as trials finish: how many are done of how many.
using CampaignProgressFn = std::function<void(int done, int trials)>;

/// The trials' summaries in seed order. A trial that throws stops the campaign: the first error
/// is rethrown once the running trials end.
std::vector<SiteVisitSummary> run_campaign(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                                           const SiteVisitOptions& options, const CampaignOptions& campaign,
                                           const CampaignProgressFn& progress = {});

}  // namespace sleipnir::eval
