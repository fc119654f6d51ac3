#pragma once
// Exact disparity images of simple scenes (a flat ground with vertical cans and boxes) seen by a
// rig at its mounting, by ray casting: the synthetic range images with known right answers that
// the contour map and the VFH are tested and measured on.

#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

/// A vertical cylinder standing on the ground, body frame (x forward, y left).
struct SceneCan {
  double x_m = 0.0, y_m = 0.0, radius_m = 0.3, height_m = 1.0;
};

/// An axis-aligned box in the body frame, from z_min_m to z_max_m above the ground.
struct SceneBox {
  double x_min_m = 0.0, x_max_m = 0.0, y_min_m = 0.0, y_max_m = 0.0, z_min_m = 0.0, z_max_m = 1.0;
};

struct ContourScene {
  bool ground = true;
  double max_range_m = 60.0;  // farther than this: unknown (sky)
  std::vector<SceneCan> cans;
  std::vector<SceneBox> boxes;
};

/// The reference view's disparity image (px, NaN where nothing is hit within max_range_m).
DisparityImage render_scene_disparity(const ContourScene& scene, const RectifiedStereo& geometry,
                                      const CameraMount& mount);

}  // namespace sleipnir::perception
