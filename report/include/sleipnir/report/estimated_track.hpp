#pragma once
// The track a run's stack believed it drove (its own pose estimates, not a simulator's truth),
// written as `sleipnir replay` and `sleipnir drive` report it: track.csv, track.png, track.kml.

#include <filesystem>
#include <string>
#include <vector>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/navigation/corridor.hpp"

namespace sleipnir::report {

struct EstimatedTrackSummary {
  double distance_m = 0.0;       // along the estimated positions
  double final_station_m = 0.0;  // of the last estimate
  int corridor_exits = 0;
};

/// Writes track.csv (one row per cycle with a pose), track.png (titled `title`) and track.kml
/// (a line named `line_name`) under `out`.
EstimatedTrackSummary write_estimated_track(const std::filesystem::path& out, const navigation::Corridor& corridor,
                                            const std::vector<control::CycleRecord>& cycles, const std::string& title,
                                            const std::string& line_name);

}  // namespace sleipnir::report
