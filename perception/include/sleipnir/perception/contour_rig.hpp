#pragma once
// The rig the contour tables are built for, read from YAML: the rectified pair's geometry and the
// camera's mounting on the vehicle (config/vfh_rig.yaml).
//
//   rig:
//     stereo: {width_px: 640, height_px: 480, fx_px: 460, fy_px: 460, cx_px: 319.5, cy_px: 239.5, baseline_m: 0.3}
//     mount: {x_m: 1.0, y_m: 0.0, height_m: 1.5, pitch_rad: 0.15, yaw_rad: 0.0, roll_rad: 0.0}

#include <string>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/stereo_geometry.hpp"

namespace sleipnir::perception {

/// RectifiedStereo with its parameter table (the shared type's fields, declared once here).
struct RigStereoParams : RectifiedStereo {
  static const core::ParamTable<RigStereoParams>& params();
};
/// CameraMount with its parameter table.
struct RigMountParams : CameraMount {
  static const core::ParamTable<RigMountParams>& params();
};

struct ContourRig {
  RigStereoParams stereo;
  RigMountParams mount;
  static const core::ParamTable<ContourRig>& params();
};

/// Reads section `rig` of a YAML file; throws core::InputError naming the file, line and key.
/// A stereo geometry with a zero size, focal length or baseline is refused.
ContourRig load_contour_rig(const std::string& path);
ContourRig parse_contour_rig(const std::string& yaml_text, const std::string& source);

}  // namespace sleipnir::perception
