#pragma once
// What a site-visit trial leaves for people, drawn with report/: per trial the true track over the
// corridor with the cans, the depth frame nearest a can (like Folsom's Fig. 3), the polar
// histogram at that moment and, with faults, their timeline. A campaign's report over many trials
// is campaign_report.hpp's.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/report/fault_timeline.hpp"
#include "sleipnir/report/track_plot.hpp"

namespace sleipnir::eval {

/// The trial's true track for the track plot.
std::vector<report::TrackPoint> truth_track(const SiteVisitResult& result);
/// The trial's faults, the true speed and the supervisor's states for the fault timeline.
report::FaultTimeline fault_timeline(const SiteVisitResult& result);

/// The pictures of one trial in `dir`: track_SEED.png, depth_SEED.png and polar_SEED.png (when a
/// can came into full view), faults_SEED.png (when faults were injected). Returns the names written.
std::vector<std::string> write_trial_pictures(const std::filesystem::path& dir, const navigation::Corridor& corridor,
                                              const SiteVisitResult& result, bool transposed_camera);

/// One trial's report folder: summary.json, track.png, track.kml, track.csv (truth and estimate
/// per control cycle, with the avoidance mode and reason) and the pictures above. Returns the names
/// written, track.png (the one to look at first) first.
std::vector<std::string> write_trial_report(const std::filesystem::path& out, const navigation::Corridor& corridor,
                                            const navigation::SpeedProfile& profile, const SiteVisitResult& result,
                                            bool transposed_camera);

}  // namespace sleipnir::eval
