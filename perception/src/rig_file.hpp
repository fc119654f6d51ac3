#pragma once
// Opening a rig file (OpenCV calibration YAML with a `rig:` kind), shared by the two-camera rig
// and the mirror box so both refuse a bad file with the same messages.

#include <string>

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

}  // namespace sleipnir::perception::detail
