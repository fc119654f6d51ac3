#pragma once
// The trials of a campaign gathered from its folders (one, or one per shard, or a shared one):
// the manifests must agree, every trial file must be whole and of that campaign, and every seed
// should be there exactly once (what is missing and what is duplicated is named).

#include <cstdint>
#include <filesystem>
#include <utility>
#include <vector>

#include "sleipnir/eval/campaign_manifest.hpp"
#include "sleipnir/eval/trial_record.hpp"

namespace sleipnir::eval {

struct MergedCampaign {
  CampaignManifest manifest;
  std::vector<std::filesystem::path> dirs;
  std::vector<TrialRecord> trials;     // seed order, each seed once (the first folder's, for a duplicate)
  std::vector<std::uint32_t> missing;  // seeds of the manifest with no trial file
  std::vector<std::pair<std::uint32_t, std::vector<std::filesystem::path>>> duplicated;  // a seed in several folders

  bool complete() const { return missing.empty() && duplicated.empty(); }
};

/// Reads the folders' manifests and trial files. Refuses (core::InputError naming the file) a
/// folder without a manifest, manifests that differ (another configuration, route, option, build
/// or seed range), and a trial file that is broken or of another campaign. Reads only.
MergedCampaign read_campaign(const std::vector<std::filesystem::path>& dirs);

/// "1, 2, 5..9, 12" for sorted seeds; at most `max_items` items, then "and N more".
std::string seed_list(const std::vector<std::uint32_t>& seeds, std::size_t max_items = 20);

}  // namespace sleipnir::eval
