#include "sleipnir/sim/mirror_box_optics.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/perception/mirror_box.hpp"
#include "mirror_box_optics_fixture.hpp"
#include "sleipnir/sim/calibration_board.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"

namespace sleipnir::sim {
namespace {

constexpr double kNorth = std::numbers::pi / 2;

// The trial's mirror box (640 x 512, f 550 px), noise-free, level, looking north.
StereoCameraOptions trial_camera() {
  StereoCameraOptions o;
  o.width_px = 640;
  o.height_px = 512;
  o.focal_px = 550.0;
  o.mount.x_m = 0.0;
  o.mount.y_m = 0.0;
  o.mount.height_m = 1.5;
  o.mount.pitch_rad = 0.1;
  o.read_noise_dn = 0.0;
  o.full_well_e = 0.0;
  return o;
}


VehiclePose north_at_origin() {
  VehiclePose p;
  p.yaw_rad = kNorth;
  return p;
}

World course_world() {
  return World({}, {trash_can(0.4, 6.0), trash_can(-1.0, 11.0), rock(2.0, 8.0), post(-2.5, 15.0)});
}

TEST(MirrorBoxOptics, ZeroOpticsFrameIsTheIdealViewsMirroredByteForByte) {
  // With all optics zero there is no margin and no warp: the frame is exactly the ideal views
  // mirrored in (the renderer without optics; `sleipnir render` against main gives the same PNGs).
  StereoCameraOptions cam = trial_camera();
  cam.read_noise_dn = 1.0;
  cam.full_well_e = 9000.0;
  const StereoRenderer r(cam);
  EXPECT_EQ(r.optics_margin_px(), 0);
  const StereoFrame f = r.render(course_world(), north_at_origin(), 0.0, 3);
  cv::Mat upper, lower;
  cv::transpose(f.left, upper);
  cv::transpose(f.right, lower);
  const cv::Mat composed = perception::compose_mirror_frame(upper, lower);
  EXPECT_EQ(cv::norm(composed, f.frame, cv::NORM_INF), 0.0);
}

TEST(MirrorBoxOptics, WarpMapsARawPixelToWhereTheModelProjectsThePoint) {
  // For points spread over the view: the raw pixel from cv::projectPoints (rotation, then the
  // distortion) must sample the ideal view where the pinhole projects the point (undistortPoints
  // built the map: two independent OpenCV paths).
  const MirrorBoxOptics optics = testing::lens_and_mirrors();
  const int w = 640, h = 256;
  const double f = 550.0;
  const OpticsWarp warp = OpticsWarp::build(optics, f, w, h);
  EXPECT_GT(warp.margin_px, 2);
  EXPECT_LT(warp.margin_px, 40);
  double worst = 0.0;
  int n = 0;
  for (int c = 0; c < 2; ++c) {
    for (double x = -0.55; x <= 0.55; x += 0.05) {
      for (double y = -0.22; y <= 0.22; y += 0.04) {
        const cv::Vec3d p(x * 7.0, y * 7.0, 7.0);
        const cv::Point2d raw = raw_half_view_pixel(optics, c == 0, f, w, h, p);
        if (raw.x < 1 || raw.y < 1 || raw.x > w - 2 || raw.y > h - 2) continue;
        cv::Mat sx, sy;
        cv::getRectSubPix(warp.map_x[c], cv::Size(1, 1), raw, sx);
        cv::getRectSubPix(warp.map_y[c], cv::Size(1, 1), raw, sy);
        const double ideal_u = f * x + 0.5 * (w - 1) + warp.margin_px, ideal_v = f * y + 0.5 * (h - 1) + warp.margin_px;
        worst = std::max(worst, std::hypot(sx.at<float>(0) - ideal_u, sy.at<float>(0) - ideal_v));
        ++n;
      }
    }
  }
  EXPECT_GT(n, 400);
  EXPECT_LT(worst, 0.02);  // bilinear interpolation of a smooth map: hundredths of a pixel
}

TEST(MirrorBoxOptics, RawFrameShowsTheIdealViewWhereTheModelSays) {
  // The renderer's raw upper and lower halves, sampled at the model's raw pixel of a scene point,
  // read the grey level the ideal view has at that point's ideal pixel; the ideal views stay what
  // the renderer without optics gives (up to a rare 1 DN from the moved principal point).
  StereoCameraOptions cam = trial_camera();
  const StereoRenderer plain(cam);
  cam.optics = testing::lens_and_mirrors();
  const StereoRenderer r(cam);
  const World world = course_world();
  const StereoFrame f = r.render(world, north_at_origin());
  const StereoFrame g = plain.render(world, north_at_origin());
  cv::Mat diff;
  cv::absdiff(f.left, g.left, diff);
  EXPECT_LE(cv::norm(diff, cv::NORM_INF), 1.0);
  EXPECT_LT(cv::countNonZero(diff), int(diff.total() / 1000));

  const perception::MirrorViews raw = perception::unmirror_frame(f.frame);
  const int w = 640, h = 256;
  double sum_model = 0.0, sum_unwarped = 0.0;
  int n = 0;
  for (int c = 0; c < 2; ++c) {
    cv::Mat ideal;
    cv::transpose(c == 0 ? f.left : f.right, ideal);
    const cv::Mat& half = c == 0 ? raw.upper : raw.lower;
    for (int v = 8; v < h - 8; v += 3) {
      for (int u = 8; u < w - 8; u += 3) {
        const cv::Vec3d p((u - 0.5 * (w - 1)) / 550.0, (v - 0.5 * (h - 1)) / 550.0, 1.0);
        const cv::Point2d q = raw_half_view_pixel(cam.optics, c == 0, 550.0, w, h, p);
        if (q.x < 1 || q.y < 1 || q.x > w - 2 || q.y > h - 2) continue;
        cv::Mat s;
        cv::getRectSubPix(half, cv::Size(1, 1), q, s, CV_32F);
        sum_model += std::abs(s.at<float>(0) - ideal.at<std::uint8_t>(v, u));
        sum_unwarped += std::abs(double(half.at<std::uint8_t>(v, u)) - ideal.at<std::uint8_t>(v, u));
        ++n;
      }
    }
  }
  ASSERT_GT(n, 20000);
  std::printf("raw frame vs ideal view: %.2f DN where the model says, %.2f DN at the same pixel (%d samples)\n",
              sum_model / n, sum_unwarped / n, n);
  // Measured: 1.24 DN mean where the model says (bilinear resampling of an edge-rich scene),
  // 10.46 DN at the same pixel without the optics (33 280 samples).
  EXPECT_LT(sum_model / n, 2.5);
  EXPECT_GT(sum_unwarped / n, 2.0 * sum_model / n);
}

TEST(MirrorBoxOptics, ChessboardCornersAppearWhereTheModelProjectsThem) {
  StereoCameraOptions cam = trial_camera();
  cam.optics = testing::lens_and_mirrors();
  perception::ChessboardOptions board;
  board.square_m = 0.08;
  const auto poses = calibration_board_poses(cam, board, 4, 7);
  ASSERT_EQ(poses.size(), 4u);
  double worst = 0.0, worst_mean = 0.0;
  for (const BoardPose& pose : poses) {
    const cv::Mat frame = render_board_frame(cam, board, pose);
    const perception::MirrorViews views = perception::unmirror_frame(frame);
    for (int c = 0; c < 2; ++c) {
      const cv::Mat& half = c == 0 ? views.upper : views.lower;
      std::vector<cv::Point2f> found;
      ASSERT_TRUE(cv::findChessboardCorners(half, cv::Size(board.inner_cols, board.inner_rows), found,
                                            cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE));
      cv::cornerSubPix(half, found, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.001));
      // findChessboardCorners may start from either end of the board: compare with the nearer order.
      double fwd = 0.0, rev = 0.0;
      std::vector<double> err_f, err_r;
      const int n = int(found.size());
      for (int i = 0; i < n; ++i) {
        const int col = i % board.inner_cols, row = i / board.inner_cols;
        const cv::Vec3d xb(col * board.square_m, row * board.square_m, 0);
        const cv::Vec3d xc = pose.rotation * xb + pose.translation_m - cv::Vec3d(0, c == 0 ? 0.0 : cam.baseline_m, 0);
        const cv::Point2d m = raw_half_view_pixel(cam.optics, c == 0, cam.focal_px, 640, 256, xc);
        err_f.push_back(cv::norm(cv::Point2d(found[i]) - m));
        err_r.push_back(cv::norm(cv::Point2d(found[n - 1 - i]) - m));
        fwd = std::max(fwd, err_f.back());
        rev = std::max(rev, err_r.back());
      }
      worst = std::max(worst, std::min(fwd, rev));
      double mean = 0.0;
      for (double e : (fwd < rev ? err_f : err_r)) mean += e / n;
      std::printf("board corners: mean %.3f px, worst %.3f px from the model\n", mean, std::min(fwd, rev));
      worst_mean = std::max(worst_mean, mean);
    }
  }
  // Measured (4 boards, 8 half-views, squares 9 to 18 px): mean 0.05 to 0.08 px, the worst corner
  // 0.19 px from the model; that is cornerSubPix's own error on a 4 x 4 box-filtered board (a
  // wrong model, e.g. the rotation's sign or a half-pixel offset, puts corners pixels away).
  EXPECT_LT(worst_mean, 0.12);
  EXPECT_LT(worst, 0.3);
}

TEST(MirrorBoxOptics, OpticsAreRefusedForThePairAndWhenTooStrong) {
  StereoCameraOptions cam = trial_camera();
  cam.layout = "pair";
  cam.optics.k1 = -0.1;
  EXPECT_THROW(StereoRenderer{cam}, core::InputError);
  cam.layout = "mirror_box";
  cam.optics.k1 = -0.9;
  cam.optics.k2 = 0.0;
  EXPECT_THROW(StereoRenderer{cam}, core::InputError);
  cam.optics.k1 = 2.0;
  EXPECT_THROW(StereoRenderer{cam}, core::InputError);
}

}  // namespace
}  // namespace sleipnir::sim
