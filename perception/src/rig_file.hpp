#pragma once
// Opening a rig file (OpenCV calibration YAML with a `rig:` kind), shared by the two-camera rig
// and the mirror box so both refuse a bad file with the same messages.

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::perception::detail {

/// Opens `path` for reading; throws core::InputError when it cannot be opened or parsed.
inline cv::FileStorage open_rig_storage(const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw core::InputError(path, "", std::string("not an OpenCV YAML file: ") + e.what());
  }
  if (!fs.isOpened()) throw core::InputError(path, "", "cannot open the rig file");
  return fs;
}

/// Opens `path` for reading and checks that its `rig` entry is `kind`; throws core::InputError otherwise.
inline cv::FileStorage open_rig_file(const std::string& path, const std::string& kind) {
  cv::FileStorage fs = open_rig_storage(path);
  if (std::string(fs["rig"]) != kind) throw core::InputError(path, "rig", "expected 'rig: " + kind + "'");
  return fs;
}

/// Reads the second view's pose relative to the first (`R`, 3 x 3, and `T`, a 3-vector: x2 = R x1 + T);
/// throws core::InputError naming the file and key when either is missing or has the wrong shape.
inline void read_rig_extrinsics(const cv::FileStorage& fs, const std::string& path, cv::Matx33d& rotation,
                                cv::Vec3d& translation_m) {
  cv::Mat r, t;
  fs["R"] >> r;
  fs["T"] >> t;
  if (r.rows != 3 || r.cols != 3) throw core::InputError(path, "R", "missing or not a 3 x 3 rotation");
  if (t.total() != 3) throw core::InputError(path, "T", "missing or not a 3-vector");
  r.convertTo(r, CV_64F);
  t.convertTo(t, CV_64F);
  for (int i = 0; i < 3; ++i) {
    translation_m[i] = t.at<double>(i);
    for (int j = 0; j < 3; ++j) rotation(i, j) = r.at<double>(i, j);
  }
}

}  // namespace sleipnir::perception::detail
