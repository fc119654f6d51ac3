#pragma once
// report.html of a campaign of site-visit trials, drawn from its summary.json object alone
// (eval/campaign_report.hpp writes both), so a campaign run on one machine and a merge of shards
// draw the same page: whether it is partial, the outcome with its bounds (success rate with the
// Wilson interval, collisions and corridor exits per km with exact Poisson bounds), the
// distributions (percentiles and the histograms), the cost per trial, the gallery of failed and
// closest trials (their pictures, seed and the command that reruns each) and a row per trial.

#include <filesystem>

#include <nlohmann/json.hpp>

namespace sleipnir::report {

/// Writes `dir`/report.html from `summary`; the pictures it names are relative to `dir`.
void write_campaign_html(const std::filesystem::path& dir, const nlohmann::json& summary);

}  // namespace sleipnir::report
