#include "sleipnir/eval/raw_frame.hpp"

#include <random>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/perception/calibration.hpp"
#include "sleipnir/control/stereo_front_end.hpp"
#include "sleipnir/sim/calibration_board.hpp"
#include "sleipnir/sim/world.hpp"

namespace sleipnir::eval {

const core::ParamTable<RawFrameOptions>& RawFrameOptions::params() {
  using O = RawFrameOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(enabled),
               "the stack gets the raw mirror-box frame (optics drawn per trial) through a calibrated rig, not the ideal views (mirror-box layout, a stack with a camera)")
          .add(SLEIPNIR_PARAM(k1_max), "", 0.0, 0.5, "largest barrel distortion drawn: k1 in [-k1_max, -k1_max / 3]")
          .add(SLEIPNIR_PARAM(k2_max), "", 0.0, 0.2, "k2 drawn in [0, k2_max]")
          .add(SLEIPNIR_PARAM(tangential_max), "", 0.0, 0.01, "p1 and p2 drawn in [-tangential_max, tangential_max]")
          .add(SLEIPNIR_PARAM(tilt_max_deg), "deg", 0.0, 2.0,
               "each virtual camera's rotation about x, y and z drawn in [-tilt_max_deg, tilt_max_deg]")
          .add(SLEIPNIR_PARAM(boards), "", 5, 100, "chessboard frames rendered to calibrate each trial's rig")
          .add(SLEIPNIR_PARAM(rig_file), "mirror-box rig for the trial's resolution to use instead of calibrating (empty: calibrate)")
          .add(SLEIPNIR_PARAM(ground_calibration),
               "the stack's camera pitch, roll and height from the ground plane seen through the rig on flat ground (else the configured mount)")
          .nest(SLEIPNIR_PARAM(ground));
  return t;
}

sim::MirrorBoxOptics draw_trial_optics(const RawFrameOptions& o, std::uint32_t seed) {
  std::mt19937_64 rng(0x5EEDB0A7ull ^ (std::uint64_t(seed) * 0x9E3779B97F4A7C15ull));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto in = [&](double lo, double hi) { return lo + (hi - lo) * 0.5 * (u(rng) + 1.0); };
  sim::MirrorBoxOptics m;
  m.k1 = -in(o.k1_max / 3.0, o.k1_max);
  m.k2 = in(0.0, o.k2_max);
  m.p1 = o.tangential_max * u(rng);
  m.p2 = o.tangential_max * u(rng);
  for (double* a : {&m.upper_rx_deg, &m.upper_ry_deg, &m.upper_rz_deg, &m.lower_rx_deg, &m.lower_ry_deg, &m.lower_rz_deg})
    *a = o.tilt_max_deg * u(rng);
  return m;
}

perception::MirrorBox trial_mirror_box(const RawFrameOptions& o, const sim::StereoCameraOptions& camera, std::uint32_t seed) {
  if (!o.rig_file.empty()) {
    const std::string path = core::resolve_project_file(o.rig_file).string();
    auto box = perception::MirrorBox::load(path);
    if (box.frame_width_px != camera.width_px || box.frame_height_px != camera.height_px)
      throw core::InputError("sim.site_visit.raw_frame", "rig_file",
                             "'" + o.rig_file + "' is not a mirror-box rig for the trial's " + std::to_string(camera.width_px) +
                                 " x " + std::to_string(camera.height_px) + " frame");
    return box;
  }
  const perception::ChessboardOptions board{9, 6, 0.08};
  const auto poses = sim::calibration_board_poses(camera, board, o.boards, int(seed % 1000000));
  std::vector<perception::CalibrationView> views;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto v = perception::unmirror_frame(sim::render_board_frame(camera, board, poses[i], 4, int(seed % 1000000) + int(i)));
    const std::string name = "sim.site_visit.raw_frame: board " + std::to_string(i);
    views.push_back({v.upper, v.lower, name + " (upper view)", name + " (lower view)"});
  }
  perception::CalibrationReport report;
  perception::MirrorBox box;
  try {
    box.calibration = perception::calibrate_stereo_views(views, board, report, true);
  } catch (const core::InputError& e) {  // too small a frame, mostly: say what to change
    throw core::InputError("sim.site_visit.raw_frame", "",
                           std::string(e.what()) + " (the trial's " + std::to_string(camera.width_px) + " x " +
                               std::to_string(camera.height_px) +
                               " frame: its boards are found from 640 x 512 up, camera_scale 0.5; or set enabled: false)");
  }
  box.frame_width_px = camera.width_px;
  box.frame_height_px = camera.height_px;
  box.fx_px = box.fy_px = box.calibration->left.fx_px();
  box.cx_px = box.calibration->left.cx_px();
  box.cy_px = box.calibration->left.cy_px();
  box.baseline_m = box.calibration->rectified.baseline_m;
  return box;
}

perception::GroundPlaneFit trial_mount(const RawFrameOptions& o, const sim::StereoCameraOptions& camera,
                                       const perception::RigInput& rig, const perception::StereoOptions& stereo,
                                       const perception::CameraMount& nominal, std::uint32_t seed) {
  sim::WorldOptions pad;  // the default world's ground, flat and clear
  pad.terrain.undulation_m = 0.0;
  const sim::World world(pad, {});
  const sim::StereoRenderer renderer(camera);
  const auto frame = renderer.render(world, world.settle(0.0, 0.0, 0.0), 0.0, 0x6A0D0000ull + seed);
  cv::Mat reference, other;
  rig.rectify(frame.frame, cv::Mat(), reference, other, "sim.site_visit.raw_frame.ground");
  perception::StereoOutput out;
  perception::StereoMatcher::create(perception::StereoMethod::kDense, stereo)->compute(reference, other, rig.geometry(), out);
  return perception::calibrate_mount_from_ground(control::untranspose(out.disparity), nominal, o.ground,
                                                 "sim.site_visit.raw_frame.ground");
}

}  // namespace sleipnir::eval
