// The calibrated mirror box end to end: chessboard frames rendered through the optics, calibrated
// with the stack's calibration (perception::calibrate_stereo_views, as `sleipnir stereo calibrate
// --mirror-box` runs it), the rig file written and read back by perception::RigInput, and the
// rectified pair checked on chessboard corners and on ranges to flat targets.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/perception/calibration.hpp"
#include "sleipnir/perception/mirror_box.hpp"
#include "mirror_box_optics_fixture.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"
#include "sleipnir/sim/calibration_board.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"

namespace sleipnir::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The trial's mirror box: 640 x 512, f 550 px, B 0.3 m, level, 1 DN read noise.
StereoCameraOptions trial_camera(const MirrorBoxOptics& optics) {
  StereoCameraOptions o;
  o.width_px = 640;
  o.height_px = 512;
  o.focal_px = 550.0;
  o.mount.x_m = 0.0;
  o.mount.y_m = 0.0;
  o.mount.height_m = 1.5;
  o.mount.pitch_rad = 0.0;
  o.read_noise_dn = 1.0;
  o.full_well_e = 0.0;
  o.optics = optics;
  return o;
}


perception::ChessboardOptions board() { return {9, 6, 0.08}; }

struct Calibrated {
  perception::StereoRig rig;
  perception::CalibrationReport report;
  std::string file;  // the rig file (rig: mirror_box with the calibration)
};

// 15 boards at the trial's resolution, calibrated as `sleipnir stereo calibrate --mirror-box` does.
Calibrated calibrate(const StereoCameraOptions& cam, int seed, const std::string& name) {
  const auto poses = calibration_board_poses(cam, board(), 15, seed);
  std::vector<perception::CalibrationView> views;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const perception::MirrorViews v = perception::unmirror_frame(render_board_frame(cam, board(), poses[i], 4, seed + int(i)));
    views.push_back({v.upper, v.lower, "board " + std::to_string(i) + " upper", "board " + std::to_string(i) + " lower"});
  }
  Calibrated c;
  c.rig = perception::calibrate_stereo_views(views, board(), c.report, true);
  perception::MirrorBox box;
  box.frame_width_px = cam.width_px;
  box.frame_height_px = cam.height_px;
  box.fx_px = box.fy_px = c.rig.left.fx_px();
  box.cx_px = c.rig.left.cx_px();
  box.cy_px = c.rig.left.cy_px();
  box.baseline_m = c.rig.rectified.baseline_m;
  box.calibration = c.rig;
  c.file = (std::filesystem::path(::testing::TempDir()) / (name + ".yaml")).string();
  box.save(c.file);
  return c;
}

const Calibrated& lens_calibration() {
  static const Calibrated c = calibrate(trial_camera(testing::lens_and_mirrors()), 3, "lens_and_mirrors");
  return c;
}

perception::RigInput load_rig(const std::string& file) {
  perception::RigOptions o;
  o.file = file;
  return perception::RigInput::load(o);
}

cv::Vec3d rotation_vector_deg(const cv::Matx33d& r) {
  cv::Vec3d v;
  cv::Rodrigues(r, v);
  return v / kDeg;
}

TEST(MirrorBoxCalibration, RecoversTheFocalLengthDistortionAndInterViewRotation) {
  const Calibrated& c = lens_calibration();
  const MirrorBoxOptics truth = testing::lens_and_mirrors();
  std::printf("%d boards; RMS upper %.3f lower %.3f stereo %.3f px\n", c.report.pairs_found, c.report.left_rms_px,
              c.report.right_rms_px, c.report.stereo_rms_px);
  EXPECT_GE(c.report.pairs_found, 13);
  EXPECT_LT(c.report.stereo_rms_px, 0.2);

  // Measured (seed 3, 14 of 15 boards found): RMS 0.08 px per view, stereo 0.11 px; fx 549.78
  // (upper) and 550.00 (lower) px against 550; cx 321.9 and 322.7, cy 127.5 and 127.8 against
  // 319.5, 127.5; k1 -0.118 and -0.120 against -0.12.
  for (const auto* cam : {&c.rig.left, &c.rig.right}) {
    std::printf("fx %.2f cx %.2f cy %.2f k1 %.4f k2 %.4f p1 %.5f p2 %.5f\n", cam->fx_px(), cam->cx_px(), cam->cy_px(),
                cam->distortion[0], cam->distortion[1], cam->distortion[2], cam->distortion[3]);
    EXPECT_NEAR(cam->fx_px(), 550.0, 0.01 * 550.0);
    // The principal point of a 640 x 256 view is the least determined: within 7 px across, 3 px along.
    EXPECT_NEAR(cam->cx_px(), 319.5, 7.0);
    EXPECT_NEAR(cam->cy_px(), 127.5, 3.0);
    // The radial distortion at the half-view's corner (r = 0.63, 14.9 px of barrel) within 1 px of
    // the lens's, k1 within 0.015 (k2 alone is not well determined on a short view).
    const double r = std::hypot(320.0, 128.0) / 550.0, r2 = r * r;
    const auto radial_px = [&](double k1, double k2) { return 550.0 * r * (k1 * r2 + k2 * r2 * r2); };
    EXPECT_NEAR(radial_px(cam->distortion[0], cam->distortion[1]), radial_px(truth.k1, truth.k2), 1.0);
    EXPECT_NEAR(cam->distortion[0], truth.k1, 0.015);
  }
  // The inter-view rotation (x_lower = R x_upper + T): true R = R_lower^T R_upper.
  const cv::Vec3d want = rotation_vector_deg(truth.rotation(false).t() * truth.rotation(true));
  const cv::Vec3d got = rotation_vector_deg(c.rig.rotation);
  std::printf("inter-view rotation deg: true (%.3f, %.3f, %.3f) recovered (%.3f, %.3f, %.3f); T (%.4f, %.4f, %.4f) m\n",
              want[0], want[1], want[2], got[0], got[1], got[2], c.rig.translation_m[0], c.rig.translation_m[1],
              c.rig.translation_m[2]);
  // About x (the mirror pitch that moves a point along the vertical baseline, i.e. biases the
  // disparity) and about the optical axis: measured 0.722 against 0.700 and 0.347 against 0.350
  // degrees; about y -0.494 against -0.350. About y the rotation and
  // the principal points' difference trade (both shift a view across the baseline): checked below
  // through the mapping of directions at infinity, which is what rectification uses.
  EXPECT_NEAR(got[0], want[0], 0.06);
  EXPECT_NEAR(got[2], want[2], 0.06);
  EXPECT_NEAR(c.rig.translation_m[1], -0.30, 0.006);
  // Directions at infinity: the recovered model takes an upper raw pixel to the lower raw pixel of
  // the same direction within 1 px of the truth (measured worst 0.64 px; 0.1 degree is 0.96 px).
  double worst = 0.0;
  for (double x = -0.5; x <= 0.5; x += 0.1) {
    for (double y = -0.18; y <= 0.18; y += 0.06) {
      const cv::Vec3d dir(x, y, 1.0);
      const cv::Point2d up = raw_half_view_pixel(truth, true, 550.0, 640, 256, dir);
      const cv::Point2d lo = raw_half_view_pixel(truth, false, 550.0, 640, 256, dir);
      std::vector<cv::Point2d> in{up}, ray;
      cv::undistortPoints(in, ray, cv::Mat(c.rig.left.camera_matrix), cv::Mat(c.rig.left.distortion));
      const cv::Vec3d d = c.rig.rotation * cv::Vec3d(ray[0].x, ray[0].y, 1.0);
      std::vector<cv::Point3d> obj{cv::Point3d(d[0], d[1], d[2])};
      std::vector<cv::Point2d> img;
      cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(c.rig.right.camera_matrix),
                        cv::Mat(c.rig.right.distortion), img);
      worst = std::max(worst, cv::norm(img[0] - lo));
    }
  }
  std::printf("directions at infinity: worst %.3f px\n", worst);
  EXPECT_LT(worst, 1.0);
}

// Corners of the board in one upright rectified view (the transpose of RigInput's output).
bool corners(const cv::Mat& transposed, std::vector<cv::Point2f>& out) {
  cv::Mat upright;
  cv::transpose(transposed, upright);
  if (!cv::findChessboardCorners(upright, cv::Size(9, 6), out, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  cv::cornerSubPix(upright, out, cv::Size(3, 3), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.001));
  return true;
}

// Epipolar error: in the upright rectified views a corner's column must be the same in both
// (the baseline is vertical); returns the RMS and the worst |x_upper - x_lower| over boards.
std::pair<double, double> epipolar_error(const perception::RigInput& rig, const StereoCameraOptions& cam, int seed) {
  const auto poses = calibration_board_poses(cam, board(), 6, seed);
  double sum = 0.0, worst = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const cv::Mat frame = render_board_frame(cam, board(), poses[i], 4, seed + int(i));
    cv::Mat ref, other;
    rig.rectify(frame, cv::Mat(), ref, other, "board");
    std::vector<cv::Point2f> a, b;
    if (!corners(ref, a) || !corners(other, b)) continue;
    // Either detection may start from the other end of the board: take the matching order.
    if (cv::norm(a.front() - b.front()) > cv::norm(a.front() - b.back())) std::reverse(b.begin(), b.end());
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double e = std::abs(a[k].x - b[k].x);
      sum += e * e;
      worst = std::max(worst, e);
      ++n;
    }
  }
  EXPECT_GT(n, 4 * 54);
  return {n ? std::sqrt(sum / n) : 1e9, worst};
}

TEST(MirrorBoxCalibration, RectifiedPairFromTheCalibratedRigHasTheCornersOnOneEpipolarLine) {
  const StereoCameraOptions cam = trial_camera(testing::lens_and_mirrors());
  const perception::RigInput calibrated = load_rig(lens_calibration().file);
  ASSERT_TRUE(calibrated.mirror_box());
  EXPECT_EQ(calibrated.capture_size(), cv::Size(640, 512));
  EXPECT_EQ(calibrated.geometry().width_px, 256);
  EXPECT_EQ(calibrated.geometry().height_px, 640);
  EXPECT_NEAR(calibrated.geometry().baseline_m, 0.30, 0.006);
  // The nominal rig (the ideal parallel mirror box) on the same frames: the mirror errors and the
  // lens show as pixels of vertical parallax.
  perception::MirrorBox nominal;
  nominal.frame_width_px = 640;
  nominal.frame_height_px = 512;
  nominal.fx_px = nominal.fy_px = 550.0;
  nominal.cx_px = 319.5;
  nominal.cy_px = 127.5;
  const std::string nominal_file = (std::filesystem::path(::testing::TempDir()) / "nominal.yaml").string();
  nominal.save(nominal_file);
  const auto [mean_c, worst_c] = epipolar_error(calibrated, cam, 101);
  const auto [mean_n, worst_n] = epipolar_error(load_rig(nominal_file), cam, 101);
  std::printf("epipolar error: calibrated RMS %.3f worst %.3f px; nominal RMS %.3f worst %.3f px\n", mean_c, worst_c,
              mean_n, worst_n);
  // Measured over 6 boards (324 corner pairs): calibrated RMS 0.14 px, the worst 0.62 px (a corner
  // near a view's edge, where the distortion fit extrapolates, and two cornerSubPix errors of up to
  // 0.2 px each on a resampled board); nominal RMS 3.5 px, worst 4.1 px.
  EXPECT_LT(mean_c, 0.25);
  EXPECT_LT(worst_c, 0.9);
  EXPECT_GT(mean_n, 2.0);
}

// Three flat textured targets facing the camera at 10, 20 and 30 m, side by side (none hides another).
World targets() {
  return World({}, {box(-3.5, 10.1, 3.0, 0.2, 4.0, 0.0), box(0.5, 20.1, 4.0, 0.2, 5.0, 0.0), box(6.8, 30.1, 4.6, 0.2, 6.0, 0.0)});
}

struct TargetRange {
  double range_m = 0.0;  // median over the target's pixels, NaN when under a tenth of them matched
  double matched = 0.0;  // fraction of the target's pixels with a disparity
};

// Dense matching of the frame through `rig`; each target's range from the median disparity over
// its ideal-view pixels (labels), eroded by 10 px so that a few pixels' shift between the ideal
// and the rectified view does not reach past the target's edge.
std::vector<TargetRange> ranges(const perception::RigInput& rig, const StereoFrame& f) {
  cv::Mat ref, other;
  rig.rectify(f.frame, cv::Mat(), ref, other, "targets");
  // The box faces carry only the obstacles' faint texture (0.3 of the medium band): at the default
  // texture_min_grey of 3 DN most windows on the 10 and 20 m targets count as bland with either
  // rig (0 % and 7 % matched). 0.5 DN lets the matcher try them, the same for both rigs.
  perception::StereoOptions options;
  options.dense.texture_min_grey = 0.5;
  auto matcher = perception::StereoMatcher::create("dense", options);
  perception::StereoOutput out;
  matcher->compute(ref, other, rig.geometry(), out);
  std::vector<TargetRange> r;
  for (int i = 0; i < 3; ++i) {
    cv::Mat mask = f.labels == i, eroded;
    cv::erode(mask, eroded, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(21, 21)));
    std::vector<float> d;
    int n = 0;
    for (int v = 0; v < eroded.rows; ++v)
      for (int u = 0; u < eroded.cols; ++u) {
        if (!eroded.at<std::uint8_t>(v, u)) continue;
        ++n;
        const float x = out.disparity.disparity.at<float>(v, u);
        if (std::isfinite(x)) d.push_back(x);
      }
    TargetRange t;
    t.matched = n ? double(d.size()) / n : 0.0;
    if (!d.empty() && t.matched > 0.1) {
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      t.range_m = rig.geometry().depth_m(d[d.size() / 2]);
    } else {
      t.range_m = std::numeric_limits<double>::quiet_NaN();
    }
    r.push_back(t);
  }
  return r;
}

TEST(MirrorBoxCalibration, AnUncorrectedHalfDegreeMirrorTiltRuinsRangesAndTheCalibrationRestoresThem) {
  // The upper mirror pitched by 0.5 degree (the virtual camera looks up): every point moves
  // 550 px * 0.0087 = 4.8 px along the vertical baseline, i.e. the disparity is biased by 4.8 px
  // (30 m is 5.5 px of disparity).
  MirrorBoxOptics tilt;
  tilt.upper_rx_deg = 0.5;
  const StereoCameraOptions cam = trial_camera(tilt);
  const StereoFrame f = StereoRenderer(cam).render(targets(), [] {
    VehiclePose p;
    p.yaw_rad = std::numbers::pi / 2;
    return p;
  }());
  const Calibrated c = calibrate(cam, 5, "tilt");
  perception::MirrorBox nominal;
  nominal.frame_width_px = 640;
  nominal.frame_height_px = 512;
  nominal.fx_px = nominal.fy_px = 550.0;
  nominal.cx_px = 319.5;
  nominal.cy_px = 127.5;
  const std::string nominal_file = (std::filesystem::path(::testing::TempDir()) / "nominal_tilt.yaml").string();
  nominal.save(nominal_file);
  const auto with_nominal = ranges(load_rig(nominal_file), f);
  const auto with_calibrated = ranges(load_rig(c.file), f);
  const double truth[3] = {10.0, 20.0, 30.0};
  for (int i = 0; i < 3; ++i) {
    std::printf("target at %.0f m: nominal rig %.2f m (%.0f %% matched), calibrated rig %.2f m (%.0f %% matched)\n", truth[i],
                with_nominal[i].range_m, 100 * with_nominal[i].matched, with_calibrated[i].range_m,
                100 * with_calibrated[i].matched);
    // Measured: calibrated 10.02, 20.08, 30.32 m (62, 93, 98 % matched); nominal 7.73, 12.56,
    // 15.97 m (-23, -37, -47 %; 52, 89, 99 % matched). The calibrated rig: within 3 %.
    EXPECT_NEAR(with_calibrated[i].range_m, truth[i], 0.03 * truth[i]) << truth[i] << " m";
    // The nominal rig: off by more than 15 % or lost.
    const double r = with_nominal[i].range_m;
    EXPECT_TRUE(!std::isfinite(r) || std::abs(r - truth[i]) > 0.15 * truth[i]) << truth[i] << " m: " << r << " m";
  }
}

}  // namespace
}  // namespace sleipnir::sim
