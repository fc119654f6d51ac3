#pragma once
// The site-visit trial through the raw mirror-box frame (sim.site_visit.raw_frame): instead of
// the renderer's ideal, already split and rectified views, the stack gets the raw sensor frame
// with a lens distortion and mirror errors drawn per trial from its seed, and rectifies it with
// perception::RigInput from a rig calibrated on chessboard frames rendered through the same
// optics at the trial's resolution (or from a given rig file). On by default, for the mirror box
// (the optics are modelled for it only) and a trial whose stack uses the camera; off, the trial
// hands the stack the renderer's ideal views.
// The rig's mounting on the vehicle is calibrated too (ground_calibration, on): the chessboards
// give the two views relative to each other, not to the vehicle, and stereoRectify turns the
// reference view by up to a degree (perception/ground_plane.hpp). As a team would on a parking lot,
// the vehicle stands on flat, clear ground (the default world's ground, flat, no obstacles), one
// frame is rectified through the calibrated rig and matched (dense), and the ground plane gives the
// stack's camera pitch, roll and height. Its yaw stays the configured one (a plane does not show it).
// What it leaves ideal: the scoring's ground truth (closest approach, the report's depth) is the
// renderer's ideal reference view, not the calibrated rectified view the stack matched.

#include <cstdint>
#include <string>

#include "sleipnir/core/params.hpp"
#include "sleipnir/perception/ground_plane.hpp"
#include "sleipnir/perception/mirror_box.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"

namespace sleipnir::eval {

struct RawFrameOptions {
  bool enabled = true;
  double k1_max = 0.15;        // |k1| drawn uniformly in [k1_max / 3, k1_max], barrel (negative)
  double k2_max = 0.05;        // k2 drawn uniformly in [0, k2_max]
  double tangential_max = 0.001;  // p1, p2 drawn uniformly in [-max, max]
  double tilt_max_deg = 0.3;   // each virtual camera's three rotations drawn uniformly in [-max, max]
  int boards = 15;             // chessboard frames rendered for the trial's calibration
  std::string rig_file;        // a mirror-box rig for the trial's resolution instead of calibrating ("" = calibrate)
  bool ground_calibration = true;  // the stack's mount from the ground plane seen through the rig (else the configured mount)
  perception::GroundPlaneOptions ground;

  static const core::ParamTable<RawFrameOptions>& params();
};

/// The trial's optics, drawn from `seed` (the same seed gives the same optics).
sim::MirrorBoxOptics draw_trial_optics(const RawFrameOptions& o, std::uint32_t seed);

/// The mirror box the stack rectifies the trial's raw frames with: `rig_file` loaded, or a
/// calibration (perception::calibrate_stereo_views, k3 fixed, 9 x 6 board of 8 cm squares) of
/// `boards` frames rendered with `camera` (the trial's, optics included); the trial's rig is
/// perception::RigInput::from_mirror_box of it, with the default perception::RigOptions (the
/// camera's mount is given to the stack by the trial itself). Throws core::InputError
/// ("sim.site_visit.raw_frame: ...") when the boards are not found or the rig does not fit.
perception::MirrorBox trial_mirror_box(const RawFrameOptions& o, const sim::StereoCameraOptions& camera, std::uint32_t seed);

/// The mount the stack uses with `rig` (ground_calibration): `nominal` with pitch, roll and height
/// from the ground plane of one frame rendered by `camera` (the trial's, optics included) standing
/// at the origin of a flat, obstacle-free world, rectified through `rig` and matched by the dense
/// matcher with `stereo`'s options. Throws core::InputError ("sim.site_visit.raw_frame.ground: ...")
/// when the ground plane is not found.
perception::GroundPlaneFit trial_mount(const RawFrameOptions& o, const sim::StereoCameraOptions& camera,
                                       const perception::RigInput& rig, const perception::StereoOptions& stereo,
                                       const perception::CameraMount& nominal, std::uint32_t seed);

}  // namespace sleipnir::eval
