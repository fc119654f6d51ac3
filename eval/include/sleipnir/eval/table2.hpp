#pragma once
// The paper's Table 2 reproduced in simulation (T. C. Folsom, "Non-pixel Robot Stereo", CIISP 2007,
// sec. III): pictures of two trash cans at tape-measured ranges, and per can the median of the
// ranges the stereo algorithm found inside a rectangle drawn around the can. "***" when nothing
// was found in the rectangle; zero or negative disparity counts as 100 m.
//
// Here each picture is rendered (sim::StereoRenderer, the configured camera) with the two cans of
// one row of the table on flat ground, the configured perception runs on the rectified pair, and
// the found range is the median of Z = f * B / d over the valid disparities inside the can's image
// box that the renderer reports. The renderer's own ground-truth disparity, measured the same way,
// separates renderer error from matcher error.
//
// Layout (the paper gives no lateral placement): can 1 stands lateral_offset_m left of the
// reference camera's optical axis, can 2 as far right, both on the ground ahead of the camera. The
// true range is the camera depth Z of the can's visible surface, as a tape measure to the can
// would give: each can is moved along the axis until the median true depth of its visible pixels
// equals the true range (place_by_depth).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/sim/world.hpp"

namespace sleipnir::eval {

/// One can of one picture: its true range and, for the paper's rows, what the paper found.
struct Table2Can {
  double true_m = 0.0;
  std::optional<double> paper_found_m;  // nullopt: the paper's "***" (or no paper value)
};

/// One picture: the paper's image number (0 for a custom layout) and its cans, left first.
struct Table2Image {
  int image = 0;
  std::vector<Table2Can> cans;
};

/// The paper's Table 2, row by row, exactly as printed (23 rows although the caption says 24).
const std::vector<Table2Image>& folsom_table2();
/// Custom pictures: the ranges two by two in order (an odd last one stands alone), no paper values.
std::vector<Table2Image> table2_custom(const std::vector<double>& ranges_m);
/// The paper's rows with these image numbers, in the paper's order; throws core::InputError
/// ("table2: ...") naming an image number the table does not have.
std::vector<Table2Image> table2_select(const std::vector<int>& image_numbers);

/// The paper's rule for a range image block (sec. III).
inline constexpr double kNonPositiveDisparityRange_m = 100.0;

enum class BoxRangeStatus {
  kRange,        // a median disparity > 0: range_m = f * B / d
  kNone,         // no valid disparity in the box: the paper's "***"
  kNonPositive,  // the median disparity is <= 0: range_m = 100 m
};

struct BoxRange {
  BoxRangeStatus status = BoxRangeStatus::kNone;
  double range_m = 0.0;               // 0 for kNone
  double median_disparity_px = 0.0;
  int valid_px = 0;                   // finite disparities inside the box
};

/// The median range inside `box_px` of `disparity` (CV_32FC1, NaN unknown) for the rig
/// `geometry`: the median of the finite disparities (the upper middle one for an even count) and
/// Z = f * B / d. The box is clipped to the image. Never throws.
BoxRange median_range_in_box(const cv::Mat& disparity, const cv::Rect& box_px,
                             const perception::RectifiedStereo& geometry);

/// "12.3", "***" or "100.0" as the paper prints a found range.
std::string to_table_text(const BoxRange& r);

struct Table2Options {
  double camera_scale = 1.0;
  double lateral_offset_m = 1.0;
  bool place_by_depth = true;
  double search_margin = 1.25;
  int frame_index = 0;

  static const core::ParamTable<Table2Options>& params();
};

/// Everything one run needs: the camera, the world and the perception of the configuration.
struct Table2Setup {
  sim::StereoCameraOptions camera;  // sim.camera (before camera_scale)
  sim::WorldOptions world;          // sim.world
  std::string perception = "dense";  // a perception::StereoMatcher: dense, sparse, bm or sgbm (the peers); "none" runs dense
  perception::StereoOptions stereo;  // the matchers' options (perception.*); bm and sgbm search the dense range
  Table2Options table2;
};

/// One can's measurement.
struct Table2Measurement {
  int image = 0;
  int can = 0;  // 1 or 2, as the paper's columns
  double true_m = 0.0;
  std::optional<double> paper_found_m;
  BoxRange found;           // from the perception's disparity
  BoxRange truth;           // from the renderer's ground-truth disparity
  double lateral_m = 0.0;   // left of the optical axis
  cv::Rect box_px;          // in the rectified reference view (transposed for the mirror box); empty: not in view
  int visible_px = 0;

  /// 100 * (found - true) / true, nullopt for "***".
  std::optional<double> error_pct() const;
};

/// One rendered picture with what perception made of it (kept for the report's picture).
struct Table2Frame {
  int image = 0;
  cv::Mat left;                          // the rectified reference view
  perception::DisparityImage disparity;  // the perception's, same view
  perception::DisparityImage truth;
  std::vector<Table2Measurement> cans;
};

/// The goal: within 5 % up to 20 m, within 10 % up to 30 m, none missing up to 30 m.
struct Table2Goal {
  double worst_pct_upto_20m = 0.0;   // largest |error| among cans with true range <= 20 m
  double worst_pct_upto_30m = 0.0;   // ... <= 30 m
  int missing_upto_30m = 0;          // "***" or 100 m among cans <= 30 m
  int cans_upto_30m = 0;
  bool met() const { return missing_upto_30m == 0 && worst_pct_upto_20m <= 5.0 && worst_pct_upto_30m <= 10.0; }
};

struct Table2Result {
  std::string perception;
  int width_px = 0, height_px = 0;   // the rendered sensor frame (each camera for a pair)
  std::string layout;
  perception::RectifiedStereo geometry;  // of the rectified pair the matcher saw
  std::vector<Table2Measurement> cans;
  std::vector<Table2Frame> frames;   // the pictures asked to be kept

  Table2Goal goal() const;
  /// {perception, layout, width_px, height_px, focal_px, baseline_m, cans: [{image, can, true_m,
  /// found_m (null for ***), paper_found_m (null for ***), truth_render_m, error_pct, ...}], goal}.
  nlohmann::json to_json() const;
  /// The table as Markdown, our found range beside the paper's and the truth.
  std::string markdown() const;
};

/// Renders and measures each picture. Pictures whose image number is in `keep_images` are kept in
/// Table2Result::frames. Throws core::InputError for invalid options.
Table2Result run_table2(const std::vector<Table2Image>& images, const Table2Setup& setup,
                        const std::vector<int>& keep_images = {});

/// The pictures asked for by default: the one with the nearest can and the one with the farthest
/// can up to 30 m.
std::vector<int> table2_picture_images(const std::vector<Table2Image>& images);

/// A picture for people: per kept frame, the upright reference view and the depth map side by
/// side, each can's box drawn with its true and found range.
cv::Mat table2_picture(const Table2Result& result, bool transposed);

}  // namespace sleipnir::eval
