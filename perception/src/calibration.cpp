#include "sleipnir/perception/calibration.hpp"

#include <algorithm>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rig_file.hpp"
#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {

void StereoRig::rectify() {
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(cv::Mat(left.camera_matrix), cv::Mat(left.distortion), cv::Mat(right.camera_matrix),
                    cv::Mat(right.distortion), cv::Size(left.width_px, left.height_px), cv::Mat(rotation),
                    cv::Mat(translation_m), r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0);
  rect_left = r1;
  rect_right = r2;
  proj_left = p1;
  proj_right = p2;
  rectified.width_px = left.width_px;
  rectified.height_px = left.height_px;
  rectified.fx_px = p1.at<double>(0, 0);
  rectified.fy_px = p1.at<double>(1, 1);
  rectified.cx_px = p1.at<double>(0, 2);
  rectified.cy_px = p1.at<double>(1, 2);
  // Horizontal: P2(0, 3) = -B f; vertical (the baseline along y after rectification): P2(1, 3).
  rectified.baseline_m = vertical() ? -p2.at<double>(1, 3) / p2.at<double>(1, 1) : -p2.at<double>(0, 3) / p2.at<double>(0, 0);
}

void StereoRig::save(const std::string& path) const {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  fs << "rig" << "two_cameras";
  left.write(fs, "left_");
  right.write(fs, "right_");
  fs << "R" << cv::Mat(rotation) << "T" << cv::Mat(translation_m);
}

StereoRig StereoRig::load(const std::string& path) {
  cv::FileStorage fs = detail::open_rig_file(path, "two_cameras");
  StereoRig rig;
  rig.left = PinholeCamera::read(fs, path, "left_");
  rig.right = PinholeCamera::read(fs, path, "right_");
  if (rig.left.width_px <= 0 || rig.left.height_px <= 0) throw core::InputError(path, "left_image_width", "missing image size");
  detail::read_rig_extrinsics(fs, path, rig.rotation, rig.translation_m);
  rig.rectify();
  return rig;
}

StereoRig calibrate_stereo(const std::vector<std::pair<std::string, std::string>>& pairs, const ChessboardOptions& board,
                           CalibrationReport& report) {
  std::vector<CalibrationView> views;
  for (const auto& [lp, rp] : pairs) {
    CalibrationView v{cv::imread(lp, cv::IMREAD_GRAYSCALE), cv::imread(rp, cv::IMREAD_GRAYSCALE), lp, rp};
    if (v.left.empty()) throw core::InputError(lp, "", "cannot read the image");
    if (v.right.empty()) throw core::InputError(rp, "", "cannot read the image");
    views.push_back(std::move(v));
  }
  return calibrate_stereo_views(views, board, report);
}

StereoRig calibrate_stereo_views(const std::vector<CalibrationView>& views, const ChessboardOptions& board,
                                 CalibrationReport& report, bool fix_k3) {
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  std::vector<cv::Point3f> object;
  for (int r = 0; r < board.inner_rows; ++r)
    for (int c = 0; c < board.inner_cols; ++c) object.emplace_back(float(c * board.square_m), float(r * board.square_m), 0.0f);
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> left_pts, right_pts;
  cv::Size size;
  report = CalibrationReport{};
  // cornerSubPix's window: up to 11 px each side, but under half a square, so that a small board
  // (a few pixels a square, as in the trials' 640 x 256 half-views) is not refined onto the
  // neighbouring corner.
  const auto refine = [&](const cv::Mat& img, std::vector<cv::Point2f>& corners) {
    double spacing = 1e9;
    for (int r = 0; r < board.inner_rows; ++r)
      for (int c = 0; c + 1 < board.inner_cols; ++c) {
        const int i = r * board.inner_cols + c;
        spacing = std::min(spacing, double(cv::norm(corners[i + 1] - corners[i])));
      }
    for (int r = 0; r + 1 < board.inner_rows; ++r)
      for (int c = 0; c < board.inner_cols; ++c) {
        const int i = r * board.inner_cols + c;
        spacing = std::min(spacing, double(cv::norm(corners[i + board.inner_cols] - corners[i])));
      }
    const int half = std::clamp(int(0.4 * spacing), 2, 11);
    const cv::TermCriteria crit(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01);
    cv::cornerSubPix(img, corners, cv::Size(half, half), cv::Size(-1, -1), crit);
  };
  for (const auto& view : views) {
    const cv::Mat& l = view.left;
    const cv::Mat& r = view.right;
    if (size.area() == 0) size = l.size();
    if (l.size() != size) throw core::InputError(view.left_source, "", "image size differs from the first pair's");
    if (r.size() != size) throw core::InputError(view.right_source, "", "image size differs from the first pair's");
    std::vector<cv::Point2f> cl, cr;
    const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
    const bool fl = cv::findChessboardCorners(l, pattern, cl, flags);
    const bool fr = fl && cv::findChessboardCorners(r, pattern, cr, flags);
    if (!fl || !fr) {
      report.skipped.push_back(fl ? view.right_source : view.left_source);
      continue;
    }
    refine(l, cl);
    refine(r, cr);
    objects.push_back(object);
    left_pts.push_back(cl);
    right_pts.push_back(cr);
  }
  report.pairs_found = int(objects.size());
  if (objects.size() < 3)
    throw core::InputError(views.empty() ? "calibration" : views.front().left_source, "",
                           "the chessboard was found in only " + std::to_string(objects.size()) + " of " +
                               std::to_string(views.size()) + " pairs; need 3");
  StereoRig rig;
  cv::Mat kl = cv::Mat::eye(3, 3, CV_64F), kr = cv::Mat::eye(3, 3, CV_64F), dl, dr, rvecs, tvecs;
  const int flags = cv::CALIB_FIX_ASPECT_RATIO | (fix_k3 ? cv::CALIB_FIX_K3 : 0);
  report.left_rms_px = cv::calibrateCamera(objects, left_pts, size, kl, dl, rvecs, tvecs, flags);
  report.right_rms_px = cv::calibrateCamera(objects, right_pts, size, kr, dr, rvecs, tvecs, flags);
  cv::Mat r, t, e, f;
  // Both cameras' intrinsics refined with the pose (the header says why they are not frozen).
  report.stereo_rms_px = cv::stereoCalibrate(objects, left_pts, right_pts, kl, dl, kr, dr, size, r, t, e, f,
                                             cv::CALIB_USE_INTRINSIC_GUESS | flags);
  const auto to_camera = [&](const cv::Mat& k, const cv::Mat& d) {
    PinholeCamera c;
    c.width_px = size.width;
    c.height_px = size.height;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) c.camera_matrix(i, j) = k.at<double>(i, j);
    for (int i = 0; i < 5 && i < int(d.total()); ++i) c.distortion[i] = d.at<double>(i);
    return c;
  };
  rig.left = to_camera(kl, dl);
  rig.right = to_camera(kr, dr);
  for (int i = 0; i < 3; ++i) {
    rig.translation_m[i] = t.at<double>(i);
    for (int j = 0; j < 3; ++j) rig.rotation(i, j) = r.at<double>(i, j);
  }
  rig.rectify();
  return rig;
}

Rectifier::Rectifier(const StereoRig& rig) {
  const cv::Size size(rig.left.width_px, rig.left.height_px);
  cv::initUndistortRectifyMap(cv::Mat(rig.left.camera_matrix), cv::Mat(rig.left.distortion), rig.rect_left, rig.proj_left,
                              size, CV_32FC1, lx_, ly_);
  cv::initUndistortRectifyMap(cv::Mat(rig.right.camera_matrix), cv::Mat(rig.right.distortion), rig.rect_right,
                              rig.proj_right, size, CV_32FC1, rx_, ry_);
}

void Rectifier::apply(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out, cv::Mat& right_out) const {
  cv::remap(left, left_out, lx_, ly_, cv::INTER_LINEAR);
  cv::remap(right, right_out, rx_, ry_, cv::INTER_LINEAR);
}

}  // namespace sleipnir::perception
