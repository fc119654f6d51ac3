#include "sleipnir/perception/contour_rig.hpp"

#include <fstream>
#include <sstream>

namespace sleipnir::perception {

const core::ParamTable<RigStereoParams>& RigStereoParams::params() {
  using O = RigStereoParams;
  static const auto t = core::ParamTable<O>()
                            .add(SLEIPNIR_PARAM(width_px), "px", 0, 100000, "rectified image width")
                            .add(SLEIPNIR_PARAM(height_px), "px", 0, 100000, "rectified image height")
                            .add(SLEIPNIR_PARAM(fx_px), "px", 0.0, 1e6, "focal length along rows")
                            .add(SLEIPNIR_PARAM(fy_px), "px", 0.0, 1e6, "focal length along columns")
                            .add(SLEIPNIR_PARAM(cx_px), "px", -1e5, 1e5, "principal point column")
                            .add(SLEIPNIR_PARAM(cy_px), "px", -1e5, 1e5, "principal point row")
                            .add(SLEIPNIR_PARAM(baseline_m), "m", 0.0, 100.0, "right camera's offset along +x");
  return t;
}

const core::ParamTable<RigMountParams>& RigMountParams::params() {
  using O = RigMountParams;
  static const auto t = core::ParamTable<O>()
                            .add(SLEIPNIR_PARAM(x_m), "m", -20.0, 20.0, "camera forward of the rear-axle origin")
                            .add(SLEIPNIR_PARAM(y_m), "m", -20.0, 20.0, "camera left of the origin")
                            .add(SLEIPNIR_PARAM(height_m), "m", 0.0, 20.0, "camera height above the ground")
                            .add(SLEIPNIR_PARAM(pitch_rad), "rad", -1.5, 1.5, "optical axis below the horizon")
                            .add(SLEIPNIR_PARAM(yaw_rad), "rad", -3.2, 3.2, "optical axis left of body x")
                            .add(SLEIPNIR_PARAM(roll_rad), "rad", -1.5, 1.5, "roll about the optical axis");
  return t;
}

const core::ParamTable<ContourRig>& ContourRig::params() {
  using O = ContourRig;
  static const auto t = core::ParamTable<O>().nest(SLEIPNIR_PARAM(stereo)).nest(SLEIPNIR_PARAM(mount));
  return t;
}

namespace {

ContourRig read_contour_rig(const core::ConfigFile& file) {
  const std::string& source = file.source();
  for (const auto& kv : file.root()) {  // a misspelled section is a mistake, not a comment
    if (!kv.first.IsScalar() || kv.first.Scalar() != "rig") {
      throw core::InputError(source, core::detail::node_position(kv.first),
                             "unknown section '" + (kv.first.IsScalar() ? kv.first.Scalar() : std::string("?")) +
                                 "'; a rig file holds only 'rig' (stereo and mount)");
    }
  }
  if (!file.root()["rig"]) throw core::InputError(source, "", "no 'rig' section (stereo and mount)");
  const auto rig = file.section<ContourRig>("rig");
  const auto& s = rig.stereo;
  if (s.width_px <= 0 || s.height_px <= 0 || s.fx_px <= 0.0 || s.fy_px <= 0.0 || s.baseline_m <= 0.0) {
    throw core::InputError(source, "rig.stereo", "width_px, height_px, fx_px, fy_px and baseline_m must all be positive");
  }
  return rig;
}

}  // namespace

ContourRig parse_contour_rig(const std::string& yaml_text, const std::string& source) {
  return read_contour_rig(core::ConfigFile::parse(yaml_text, source));
}

ContourRig load_contour_rig(const std::string& path) { return read_contour_rig(core::ConfigFile::load(path)); }

}  // namespace sleipnir::perception
