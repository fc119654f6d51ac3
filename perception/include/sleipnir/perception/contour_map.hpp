#pragma once
// The contour map (Marti, section 4): each pixel of a disparity image classified against the
// cutting-surface tables (ground, obstacle, overhead), and the quantised range image. The obstacle
// contour also gives the per-column sector values of the vector field histogram (section 5): each
// obstacle cell adds its disparity to its column's value, so nearer obstacles count more.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/perception/cutting_surface.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

enum class ContourClass : std::uint8_t {
  kUnknown = 0,   // no disparity
  kGround = 1,    // below the obstacle surface, or beyond the obstacle volume's range
  kObstacle = 2,  // between the obstacle surface and the overhead surface, within obstacle_max_range_m
  kOverhead = 3,  // above the overhead surface: passable underneath
};

struct ContourMap {
  cv::Mat classes;                             // CV_8UC1 ContourClass per pixel
  std::vector<float> column_weight;            // VFH sector value per column: sum of obstacle-cell disparities (px)
  std::vector<float> column_max_disparity_px;  // nearest obstacle per column (0 when none)
  std::vector<int> column_max_row;             // image row of that nearest obstacle cell (-1 when none)
  int obstacle_cells = 0;
  double t_s = 0.0;                            // capture time of the disparity image
};

/// Status of a classification (hot loop: no exceptions).
enum class ContourStatus { kOk, kSizeMismatch, kNotFloat };

/// Classifies `disparity` against `tables` into `out` (buffers reused): pixel comparisons, then the
/// obstacle runs shorter than options().min_obstacle_extent_m in their column become unknown.
ContourStatus classify_contours(const DisparityImage& disparity, const CuttingSurfaceTables& tables, ContourMap& out);

/// The quantised range image: the range band (0 .. count-1) of each pixel, 255 where unknown.
ContourStatus quantise_range(const DisparityImage& disparity, const CuttingSurfaceTables& tables, cv::Mat& bands);


}  // namespace sleipnir::perception
