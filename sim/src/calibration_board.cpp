#include "sleipnir/sim/calibration_board.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <opencv2/calib3d.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/mirror_box.hpp"

namespace sleipnir::sim {

namespace {

constexpr double kBlack = 30.0, kWhite = 220.0, kBackground = 128.0;

// Grey level of board point (x, y) (board coordinates, m).
double board_grey(const perception::ChessboardOptions& b, double x, double y) {
  const double s = b.square_m;
  const double i = std::floor(x / s), j = std::floor(y / s);  // square index; squares -1 .. cols-1
  if (i < -2 || j < -2 || i > b.inner_cols || j > b.inner_rows) return kBackground;
  if (i < -1 || j < -1 || i > b.inner_cols - 1 || j > b.inner_rows - 1) return kWhite;  // quiet zone
  return (int(i + j) & 1) ? kWhite : kBlack;
}

cv::Matx33d rot(const cv::Vec3d& axis_angle) {
  cv::Matx33d r;
  cv::Rodrigues(axis_angle, r);
  return r;
}

}  // namespace

cv::Mat render_board_frame(const StereoCameraOptions& camera, const perception::ChessboardOptions& board,
                           const BoardPose& pose, int supersample, int seed) {
  const StereoRenderer check(camera);  // validates the options
  if (!check.mirror_box()) throw core::InputError("camera", "layout", "chessboard frames are rendered for the mirror box");
  const int w = camera.width_px, h = camera.height_px / 2, ss = std::max(1, supersample);
  const cv::Matx33d k = half_view_camera_matrix(camera.focal_px, w, h);
  const cv::Vec3d normal(pose.rotation(0, 2), pose.rotation(1, 2), pose.rotation(2, 2));
  const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-10);
  cv::Mat halves[2];
  // Rays (normalised x/z, y/z in the ideal frame) at every pixel centre of a grid one pixel wider
  // on each side; a sub-sample's ray is interpolated bilinearly from them (the map is smooth: the
  // interpolation error is far below a thousandth of a pixel), so undistortPoints runs once a pixel.
  const int gw = w + 2, gh = h + 2;
  std::vector<cv::Point2f> grid(std::size_t(gw) * gh), rays;
  for (int v = 0; v < gh; ++v)
    for (int u = 0; u < gw; ++u) grid[std::size_t(v) * gw + u] = cv::Point2f(float(u - 1), float(v - 1));
  for (int c = 0; c < 2; ++c) {
    const bool upper = c == 0;
    const cv::Vec3d origin(0, upper ? 0.0 : camera.baseline_m, 0);
    const double reach = normal.dot(pose.translation_m - origin);
    // Raw pixel -> undistorted ray of the rotated camera -> the ideal frame.
    cv::undistortPoints(grid, rays, k, camera.optics.distortion(), camera.optics.rotation(upper), cv::noArray(), crit);
    const auto ray = [&](double x, double y) {  // x, y in raw pixels, inside [-1, w] x [-1, h]
      const int x0 = std::clamp(int(std::floor(x)), -1, w - 1), y0 = std::clamp(int(std::floor(y)), -1, h - 1);
      const double ax = x - x0, ay = y - y0;
      const cv::Point2f* r0 = &rays[std::size_t(y0 + 1) * gw + (x0 + 1)];
      const cv::Point2f* r1 = r0 + gw;
      const double rx = (1 - ay) * ((1 - ax) * r0[0].x + ax * r0[1].x) + ay * ((1 - ax) * r1[0].x + ax * r1[1].x);
      const double ry = (1 - ay) * ((1 - ax) * r0[0].y + ax * r0[1].y) + ay * ((1 - ax) * r1[0].y + ax * r1[1].y);
      return cv::Vec3d(rx, ry, 1.0);
    };
    cv::Mat half(h, w, CV_32FC1);
    for (int v = 0; v < h; ++v) {
      float* out = half.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        double sum = 0.0;
        for (int a = 0; a < ss; ++a) {
          for (int b = 0; b < ss; ++b) {
            const cv::Vec3d d = ray(u + (b + 0.5) / ss - 0.5, v + (a + 0.5) / ss - 0.5);
            const double along = normal.dot(d);
            const double t = std::abs(along) > 1e-12 ? reach / along : -1.0;
            if (t <= 0) {
              sum += kBackground;
              continue;
            }
            const cv::Vec3d on_board = pose.rotation.t() * (origin + t * d - pose.translation_m);
            sum += board_grey(board, on_board[0], on_board[1]);
          }
        }
        out[u] = float(sum / (ss * ss));
      }
    }
    if (camera.read_noise_dn > 0) {
      cv::Mat noise(h, w, CV_32FC1);
      cv::RNG rng(std::uint64_t(seed) * 2 + c + 1);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, camera.read_noise_dn);
      half += noise;
    }
    half.convertTo(halves[c], CV_8UC1);  // rounds and saturates
  }
  return perception::compose_mirror_frame(halves[0], halves[1]);
}

std::vector<BoardPose> calibration_board_poses(const StereoCameraOptions& camera, const perception::ChessboardOptions& board,
                                               int count, int seed) {
  const int w = camera.width_px, h = camera.height_px / 2;
  const double f = camera.focal_px, cx = 0.5 * (w - 1), cy = 0.5 * (h - 1);
  const double s = board.square_m;
  const double bw = (board.inner_cols + 3) * s, bh = (board.inner_rows + 3) * s;  // with the quiet zone
  std::mt19937_64 rng(std::uint64_t(seed) * 0x9E3779B97F4A7C15ull + 17);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  constexpr double deg = std::numbers::pi / 180.0;
  std::vector<BoardPose> poses;
  for (int attempt = 0; int(poses.size()) < count && attempt < 200000; ++attempt) {
    const double frac = 0.35 + 0.4 * uni(rng);
    const double z = bh * f / (frac * h);
    // Centre of the board within the view, then a tilt and a roll.
    const double ux = (uni(rng) - 0.5) * w, vy = (uni(rng) - 0.5) * h;
    const cv::Vec3d centre(ux * z / f, vy * z / f, z);
    const cv::Matx33d r = rot(cv::Vec3d(0, 0, (uni(rng) * 2 - 1) * 15 * deg)) *
                          rot(cv::Vec3d((uni(rng) * 2 - 1) * 35 * deg, 0, 0)) * rot(cv::Vec3d(0, (uni(rng) * 2 - 1) * 35 * deg, 0));
    BoardPose p;
    p.rotation = r;
    // The board's centre (inner-corner coordinates) at `centre`.
    const cv::Vec3d mid(0.5 * (board.inner_cols - 1) * s, 0.5 * (board.inner_rows - 1) * s, 0);
    p.translation_m = centre - r * mid;
    bool fits = true;
    for (int corner = 0; corner < 4 && fits; ++corner) {
      const cv::Vec3d b(corner & 1 ? bw - 2 * s : -2 * s + 0.0, corner & 2 ? bh - 2 * s : -2 * s + 0.0, 0);
      const cv::Vec3d xc = r * b + p.translation_m;
      for (double dy : {0.0, camera.baseline_m}) {
        const double zc = xc[2];
        if (zc < 0.3) {
          fits = false;
          break;
        }
        const double u = f * xc[0] / zc + cx, v = f * (xc[1] - dy) / zc + cy;
        if (u < 4 || u > w - 5 || v < 4 || v > h - 5) fits = false;
      }
    }
    if (fits) poses.push_back(p);
  }
  if (int(poses.size()) < count)
    throw core::InputError("camera", "", "no room for a chessboard in both half-views (" + std::to_string(w) + " x " +
                                             std::to_string(h) + " px, baseline " + std::to_string(camera.baseline_m) + " m)");
  return poses;
}

}  // namespace sleipnir::sim
