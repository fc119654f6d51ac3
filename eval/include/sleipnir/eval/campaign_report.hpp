#pragma once
// A campaign's report from its trial files (campaign_merge.hpp): summary.json with the
// statistics a safety case can use (campaign_statistics.hpp), the distributions' histograms, a
// gallery of every failed trial and the closest ones (their pictures copied, the seed and the one
// command that reruns each) and report.html (report/campaign_html.hpp). A merge of shards and a
// campaign run on one machine write the same report.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "sleipnir/eval/campaign_merge.hpp"

namespace sleipnir::eval {

struct CampaignReportOptions {
  int closest_in_gallery = 5;  // the trials with the smallest closest approach shown beside the failed ones
  bool interrupted = false;    // the run was stopped (SIGINT, SIGTERM) before its trials were done
};

/// The summary (summary.json) of `campaign`, written for the report folder `out`:
///   partial (seeds missing or duplicated, or interrupted), interrupted, missing_seeds, duplicated_seeds; campaign (seeds, config_id, build, route, options);
///   trials, succeeded, failed, success_rate, success_rate_wilson95 {estimate, lower, upper};
///   distance_km, collisions, collisions_per_km, corridor_exits, corridor_exits_per_km (exact
///   Poisson 95 % bounds); min_clearance_m, mean_speed_mps; distributions (closest_approach_m,
///   max_abs_lateral_offset_m, min_boundary_distance_m, time_s: percentiles); cost (wall_s and
///   cpu_s per trial, totals: what varies from run to run); histograms; failures; gallery (seed,
///   why, pictures, command); per_trial (each trial's summary with wall_s, cpu_s, host).
nlohmann::json campaign_summary(const MergedCampaign& campaign, const std::filesystem::path& out,
                                const CampaignReportOptions& options = {});

/// Writes out/summary.json, out/report.html, out/campaign.yaml (the configuration text, which
/// the rerun commands read), out/closest_approach.png, out/lateral_offset.png and out/gallery/
/// (the gallery's pictures, copied). Writes nothing into a campaign's trials folder: an `out`
/// there is refused (core::InputError). Returns the summary.
nlohmann::json write_campaign_report(const std::filesystem::path& out, const MergedCampaign& campaign,
                                     const CampaignReportOptions& options = {});

/// The summary without its per-trial lists (per_trial, gallery): what `--json` prints.
nlohmann::json campaign_brief(const nlohmann::json& summary);

/// One line for a person: "S of N trials succeeded (P %, 95 % interval [L, U] %); collisions C;
/// corridor exits E; D km; closest approach X m; mean speed V m/s".
std::string campaign_line(const nlohmann::json& summary);

}  // namespace sleipnir::eval
