#pragma once
// The VFH polar histogram as a person reads it: sector values as bars around the vehicle (forward
// up), blocked sectors red, free green, the chosen direction black, the corridor's target orange.

#include <vector>

#include <opencv2/core.hpp>

namespace sleipnir::report {

/// `values` per sector (ENU, sector k centred on k * 2 pi / n), `masked` (empty: none blocked), the
/// vehicle's heading, the chosen direction (drawn when `chosen`) and the corridor's target (rad, ENU).
cv::Mat polar_histogram_picture(const std::vector<double>& values, const std::vector<unsigned char>& masked,
                                double heading_rad, double chosen_rad, bool chosen, double target_rad, int size_px = 420);

}  // namespace sleipnir::report
