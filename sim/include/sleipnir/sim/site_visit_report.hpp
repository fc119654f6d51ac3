#pragma once
// Pictures and the HTML report of site-visit trials: per trial the driven track over the corridor
// with the cans, the depth frame nearest a can (like Folsom's Fig. 3), and the polar histogram at
// that moment; one summary table over all trials.

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sleipnir/sim/site_visit.hpp"

namespace sleipnir::sim {

/// A polar plot of the VFH histogram: sector values as bars around the vehicle (forward up),
/// blocked sectors red, free green, the chosen direction white, the corridor's target yellow.
cv::Mat polar_histogram_picture(const std::vector<double>& values, const std::vector<unsigned char>& masked,
                                double heading_rad, double chosen_rad, bool chosen, double target_rad, int size_px = 420);

/// The reference image beside its false-colour disparity (near red, far blue, unknown purple).
cv::Mat depth_picture(const cv::Mat& reference_view, const perception::DisparityImage& disparity, bool transposed);

/// The three pictures of one trial, written as track_SEED.png, depth_SEED.png, polar_SEED.png in `dir`.
void write_trial_pictures(const std::filesystem::path& dir, const navigation::Corridor& corridor,
                          const SiteVisitResult& result, bool transposed_camera);

/// report.html: the campaign's summary table and each trial's row with its pictures (relative links).
void write_report_html(const std::filesystem::path& dir, const nlohmann::json& summary);

/// The campaign summary over trials (trials, succeeded, collisions, corridor_exits, min_clearance_m,
/// mean_speed_mps, per_trial).
nlohmann::json campaign_summary(const std::vector<SiteVisitSummary>& trials);

}  // namespace sleipnir::sim
