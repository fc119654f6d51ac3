#include "sleipnir/perception/camera.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception {

cv::Point2d PinholeCamera::project(const Eigen::Vector3d& p) const {
  std::vector<cv::Point3d> obj{{p.x(), p.y(), p.z()}};
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(camera_matrix), cv::Mat(distortion), img);
  return img[0];
}

cv::Point2d PinholeCamera::normalised(const cv::Point2d& pixel) const {
  std::vector<cv::Point2d> in{pixel}, out;
  cv::undistortPoints(in, out, cv::Mat(camera_matrix), cv::Mat(distortion));
  return out[0];
}

PinholeCamera PinholeCamera::read(const cv::FileStorage& fs, const std::string& path, const std::string& prefix) {
  PinholeCamera c;
  cv::Mat k, d;
  fs[prefix + "camera_matrix"] >> k;
  fs[prefix + "distortion_coefficients"] >> d;
  if (k.rows != 3 || k.cols != 3) throw core::InputError(path, prefix + "camera_matrix", "missing or not a 3 x 3 matrix");
  if (d.total() != 4 && d.total() != 5)
    throw core::InputError(path, prefix + "distortion_coefficients", "missing or not 4 or 5 coefficients");
  k.convertTo(k, CV_64F);
  d.convertTo(d, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) c.camera_matrix(r, col) = k.at<double>(r, col);
  for (int i = 0; i < int(d.total()); ++i) c.distortion[i] = d.at<double>(i);
  if (!(c.fx_px() > 0.0 && c.fy_px() > 0.0))
    throw core::InputError(path, prefix + "camera_matrix", "focal lengths must be positive");
  const cv::FileNode w = fs[prefix + "image_width"], h = fs[prefix + "image_height"];
  if (!w.empty()) c.width_px = int(w);
  if (!h.empty()) c.height_px = int(h);
  return c;
}

PinholeCamera PinholeCamera::load(const std::string& path, const std::string& prefix) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw core::InputError(path, "", std::string("not an OpenCV YAML file: ") + e.what());
  }
  if (!fs.isOpened()) throw core::InputError(path, "", "cannot open the calibration file");
  return read(fs, path, prefix);
}

void PinholeCamera::write(cv::FileStorage& fs, const std::string& prefix) const {
  fs << prefix + "image_width" << width_px << prefix + "image_height" << height_px;
  fs << prefix + "camera_matrix" << cv::Mat(camera_matrix);
  fs << prefix + "distortion_coefficients" << cv::Mat(distortion);
}

}  // namespace sleipnir::perception
