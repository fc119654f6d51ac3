#pragma once
// report.html of a campaign of site-visit trials: the summary table over all trials, a row per
// trial, and each trial's pictures (track_SEED.png, depth_SEED.png, polar_SEED.png, relative
// links). It reads the campaign's summary.json object, so a merged campaign draws the same page.

#include <filesystem>

#include <nlohmann/json.hpp>

namespace sleipnir::report {

/// Writes `dir`/report.html from `summary` (trials, succeeded, success_rate, collisions,
/// corridor_exits, min_clearance_m, mean_speed_mps, per_trial: each trial's summary).
void write_campaign_html(const std::filesystem::path& dir, const nlohmann::json& summary);

}  // namespace sleipnir::report
