#include "sleipnir/perception/mirror_box.hpp"

#include <utility>

#include <opencv2/core/persistence.hpp>

#include "rig_file.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"

namespace sleipnir::perception {

MirrorViews unmirror_frame(const cv::Mat& frame, const std::string& source) {
  if (frame.empty()) throw core::InputError(source, "", "empty frame");
  if (frame.rows % 2 != 0)
    throw core::InputError(source, "", "frame height " + std::to_string(frame.rows) + " px is odd; the two views need H/2 rows each");
  const int half = frame.rows / 2;
  MirrorViews v;
  cv::flip(frame.rowRange(0, half), v.upper, 1);         // mirrored left to right
  cv::flip(frame.rowRange(half, frame.rows), v.lower, -1);  // mirrored and upside down
  return v;
}

MirrorPair split_mirror_frame(const cv::Mat& frame, const std::string& source) {
  const MirrorViews v = unmirror_frame(frame, source);
  MirrorPair p;
  cv::transpose(v.upper, p.reference);
  cv::transpose(v.lower, p.other);
  return p;
}

cv::Mat compose_mirror_frame(const cv::Mat& upper, const cv::Mat& lower) {
  CV_Assert(upper.size() == lower.size() && upper.type() == lower.type());
  cv::Mat frame(upper.rows * 2, upper.cols, upper.type());
  cv::flip(upper, frame.rowRange(0, upper.rows), 1);
  cv::Mat bottom = frame.rowRange(upper.rows, frame.rows);
  cv::flip(lower, bottom, -1);
  return frame;
}

RectifiedStereo MirrorBox::rectified() const {
  RectifiedStereo g;
  if (calibration) {  // stereoRectify's upright pair, transposed
    const RectifiedStereo& u = calibration->rectified;
    g.width_px = u.height_px;
    g.height_px = u.width_px;
    g.fx_px = u.fy_px;
    g.fy_px = u.fx_px;
    g.cx_px = u.cy_px;
    g.cy_px = u.cx_px;
    g.baseline_m = u.baseline_m;
    return g;
  }
  g.width_px = frame_height_px / 2;  // transposed
  g.height_px = frame_width_px;
  g.fx_px = fy_px;
  g.fy_px = fx_px;
  g.cx_px = cy_px;
  g.cy_px = cx_px;
  g.baseline_m = baseline_m;
  return g;
}

MirrorBox MirrorBox::load(const std::string& path) {
  cv::FileStorage fs = detail::open_rig_file(path, "mirror_box");
  MirrorBox m;
  const auto num = [&](const char* key, double& v, double lo, double hi) {
    const cv::FileNode n = fs[key];
    if (n.empty() || (!n.isReal() && !n.isInt())) throw core::InputError(path, key, "missing or not a number");
    v = double(n);
    if (!(v >= lo && v <= hi))
      throw core::InputError(path, key, std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  double w = 0, h = 0;
  num("frame_width", w, 2, 100000);
  num("frame_height", h, 2, 100000);
  m.frame_width_px = int(w);
  m.frame_height_px = int(h);
  num("fx", m.fx_px, 1, 1e6);
  num("fy", m.fy_px, 1, 1e6);
  num("cx", m.cx_px, -1e5, 1e5);
  num("cy", m.cy_px, -1e5, 1e5);
  num("baseline_m", m.baseline_m, 1e-4, 100);
  if (!fs["upper_camera_matrix"].empty() || !fs["lower_camera_matrix"].empty() || !fs["R"].empty()) {
    StereoRig rig;
    rig.left = PinholeCamera::read(fs, path, "upper_");
    rig.right = PinholeCamera::read(fs, path, "lower_");
    for (const auto& [cam, key] : {std::pair{&rig.left, "upper_image_width"}, std::pair{&rig.right, "lower_image_width"}}) {
      if (cam->width_px != m.frame_width_px || cam->height_px * 2 != m.frame_height_px)
        throw core::InputError(path, key, "a calibrated half-view must be " + std::to_string(m.frame_width_px) + " x " +
                                              std::to_string(m.frame_height_px / 2) + " px, not " + std::to_string(cam->width_px) +
                                              " x " + std::to_string(cam->height_px));
    }
    detail::read_rig_extrinsics(fs, path, rig.rotation, rig.translation_m);
    if (!rig.vertical() || !(rig.translation_m[1] < 0))
      throw core::InputError(path, "T", "the lower view must sit below the upper one (T about (0, -B, 0)), not (" +
                                            std::to_string(rig.translation_m[0]) + ", " + std::to_string(rig.translation_m[1]) +
                                            ", " + std::to_string(rig.translation_m[2]) + ")");
    rig.rectify();
    m.calibration = std::move(rig);
  }
  return m;
}

std::string MirrorBox::to_yaml() const {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "rig" << "mirror_box" << "frame_width" << frame_width_px << "frame_height" << frame_height_px << "fx" << fx_px
     << "fy" << fy_px << "cx" << cx_px << "cy" << cy_px << "baseline_m" << baseline_m;
  if (calibration) {
    calibration->left.write(fs, "upper_");
    calibration->right.write(fs, "lower_");
    fs << "R" << cv::Mat(calibration->rotation) << "T" << cv::Mat(calibration->translation_m);
  }
  return fs.releaseAndGetString();
}

void MirrorBox::save(const std::string& path) const { core::write_text(path, to_yaml()); }

}  // namespace sleipnir::perception
