#include "sleipnir/report/track_plot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"

namespace sleipnir::report {

double nice_tick_step(double span, int target_ticks) {
  const double raw = span / std::max(target_ticks, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10.0 * mag;
}

void write_png(const std::string& path, const cv::Mat& image) {
  // Encoded here and written by core::write_bytes: imwrite reports no full disk or short write.
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) ext = ".png";
  std::vector<std::uint8_t> bytes;
  try {
    if (!cv::imencode(ext, image, bytes)) throw core::IoError(path, "cannot encode the picture as " + ext);
  } catch (const cv::Exception& e) {
    throw core::IoError(path, "cannot encode the picture as " + ext + ": OpenCV: " + e.err);
  }
  core::write_bytes(path, bytes);
}

namespace {

const cv::Scalar kAxis(60, 60, 60), kGrid(225, 225, 225);

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale, const cv::Scalar& c) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

// The plot's metre frame: bounds, scale and margins, and the pixel of an ENU point.
struct Frame {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  double scale = 1.0;  // px per metre, the same on both axes
  int left = 90, right = 140, top = 70, bottom = 70, w = 0, h = 0;

  void grow(double x, double y) { x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y); }
  cv::Point px(double x, double y) const {
    return {int(std::lround(left + (x - x0) * scale)), int(std::lround(top + (y1 - y) * scale))};
  }
  void fit(int max_size_px) {
    if (x0 > x1) x0 = -1.0, x1 = 1.0, y0 = -1.0, y1 = 1.0;  // nothing to draw
    const double pad = 0.03 * std::max(x1 - x0, y1 - y0) + 1.0;
    x0 -= pad, x1 += pad, y0 -= pad, y1 += pad;
    scale = max_size_px / std::max(x1 - x0, y1 - y0);
    w = int(std::ceil((x1 - x0) * scale)) + left + right;
    h = int(std::ceil((y1 - y0) * scale)) + top + bottom;
  }
};

// The corridor's segments shown (all, or those overlapping the station range).
std::vector<bool> shown_segments(const navigation::Corridor& corridor, const TrackPlotOptions& o) {
  const double s_lo = o.from_station_m >= 0 ? o.from_station_m : 0.0;
  const double s_hi = o.to_station_m >= 0 ? o.to_station_m : corridor.length_m();
  std::vector<bool> shown(corridor.route().waypoints.size() > 0 ? corridor.route().waypoints.size() - 1 : 0);
  for (std::size_t i = 0; i < shown.size(); ++i)
    shown[i] = corridor.waypoint_station_m(i + 1) >= s_lo && corridor.waypoint_station_m(i) <= s_hi;
  return shown;
}

// The corridor: the union of the segments' capsules filled, the centreline and its waypoints.
void draw_corridor(cv::Mat& img, const Frame& f, const navigation::Corridor& corridor,
                   const std::vector<std::vector<Eigen::Vector2d>>& outlines, const std::vector<bool>& shown) {
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    if (!shown[i]) continue;
    std::vector<cv::Point> poly;
    for (const auto& p : outlines[i]) poly.push_back(f.px(p.x(), p.y()));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(200, 235, 250), cv::LINE_AA);
  }
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    if (!shown[i]) continue;
    const auto a = corridor.waypoint_enu(i), b = corridor.waypoint_enu(i + 1);
    cv::line(img, f.px(a.x(), a.y()), f.px(b.x(), b.y()), cv::Scalar(140, 140, 140), 1, cv::LINE_AA);
    cv::circle(img, f.px(a.x(), a.y()), 3, cv::Scalar(120, 120, 120), -1, cv::LINE_AA);
  }
}

// Grid and axes with metre labels; tick steps per axis, so that a long thin route still gets a
// few ticks across.
void draw_axes(cv::Mat& img, const Frame& f, const TrackPlotOptions& o) {
  const double span_x = f.x1 - f.x0, span_y = f.y1 - f.y0;
  const double step_x = nice_tick_step(span_x, std::max(3, int(8 * span_x / std::max(span_x, span_y))));
  const double step_y = nice_tick_step(span_y, std::max(3, int(8 * span_y / std::max(span_x, span_y))));
  auto label = [](double v) { return fmt::format("{:g}", std::abs(v) < 1e-9 ? 0.0 : v); };
  for (double x = std::ceil(f.x0 / step_x) * step_x; x <= f.x1; x += step_x) {
    cv::line(img, f.px(x, f.y0), f.px(x, f.y1), kGrid, 1);
    const auto p = f.px(x, f.y0);
    text(img, label(x), {p.x - 15, p.y + 20}, 0.45, kAxis);
  }
  for (double y = std::ceil(f.y0 / step_y) * step_y; y <= f.y1; y += step_y) {
    cv::line(img, f.px(f.x0, y), f.px(f.x1, y), kGrid, 1);
    const auto p = f.px(f.x0, y);
    text(img, label(y), {p.x - 70, p.y + 5}, 0.45, kAxis);
  }
  cv::rectangle(img, f.px(f.x0, f.y1), f.px(f.x1, f.y0), kAxis, 1);
  text(img, "east (m)", {f.left + (f.w - f.left - f.right) / 2 - 30, f.h - 20}, 0.55, kAxis);
  text(img, "north (m)", {8, f.top - 15}, 0.55, kAxis);
  if (!o.title.empty()) text(img, o.title, {f.left, 28}, 0.6, cv::Scalar(0, 0, 0));
  if (!o.subtitle.empty()) text(img, o.subtitle, {f.left, 50}, 0.45, kAxis);
}

// The turbo colour of a speed on a scale up to vmax.
class SpeedColours {
 public:
  explicit SpeedColours(double vmax) : vmax_(vmax) {
    cv::Mat lut(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) lut.at<uchar>(0, i) = uchar(i);
    cv::applyColorMap(lut, colours_, cv::COLORMAP_TURBO);
  }
  cv::Scalar operator()(double v) const {
    const auto c = colours_.at<cv::Vec3b>(0, std::clamp(int(v / vmax_ * 255.0), 0, 255));
    return {double(c[0]), double(c[1]), double(c[2])};
  }
  double vmax() const { return vmax_; }

 private:
  double vmax_;
  cv::Mat colours_;
};

void draw_track(cv::Mat& img, const Frame& f, const std::vector<TrackPoint>& track, const SpeedColours& colour) {
  for (std::size_t i = 1; i < track.size(); ++i) {
    if (!track[i].joined) continue;
    const auto a = f.px(track[i - 1].east_m, track[i - 1].north_m), b = f.px(track[i].east_m, track[i].north_m);
    if (track[i].colour) {
      cv::line(img, a, b, cv::Scalar(180, 180, 180), 1, cv::LINE_AA);
    } else {
      cv::line(img, a, b, colour(track[i].speed_mps), 2, cv::LINE_AA);
    }
  }
  for (const auto& t : track)
    if (t.colour) cv::circle(img, f.px(t.east_m, t.north_m), 3, *t.colour, cv::FILLED, cv::LINE_AA);
  for (std::size_t i = 1; i < track.size(); ++i) {
    if (track[i - 1].inside && !track[i].inside) {
      cv::drawMarker(img, f.px(track[i].east_m, track[i].north_m), cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 14, 2);
    }
  }
  if (!track.empty()) {
    cv::drawMarker(img, f.px(track.front().east_m, track.front().north_m), cv::Scalar(0, 160, 0), cv::MARKER_TRIANGLE_UP, 14, 2);
    cv::drawMarker(img, f.px(track.back().east_m, track.back().north_m), cv::Scalar(0, 0, 0), cv::MARKER_SQUARE, 12, 2);
  }
}

// Obstacles on top of the track: true size is a few pixels on a long course, so a ring and a label.
void draw_obstacles(cv::Mat& img, const Frame& f, const std::vector<PlotCircle>& obstacles) {
  for (const auto& ob : obstacles) {
    const cv::Point c = f.px(ob.centre_enu_m.x(), ob.centre_enu_m.y());
    if (!ob.outline_enu_m.empty()) {
      std::vector<cv::Point> poly;
      for (const auto& p : ob.outline_enu_m) poly.push_back(f.px(p.x(), p.y()));
      cv::Mat tinted = img.clone();
      cv::fillPoly(tinted, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(60, 170, 60), cv::LINE_AA);
      cv::addWeighted(tinted, 0.35, img, 0.65, 0.0, img);
      cv::polylines(img, poly, true, cv::Scalar(30, 120, 30), 2, cv::LINE_AA);
      if (!ob.label.empty()) text(img, ob.label, poly.front() + cv::Point(6, -8), 0.45, cv::Scalar(30, 120, 30));
      continue;
    }
    const int r = std::max(2, int(ob.radius_m * f.scale));
    cv::circle(img, c, r, cv::Scalar(40, 40, 40), -1, cv::LINE_AA);
    cv::circle(img, c, std::max(9, r + 6), cv::Scalar(200, 0, 200), 2, cv::LINE_AA);
    if (!ob.label.empty()) text(img, ob.label, c + cv::Point(12, -10), 0.45, cv::Scalar(200, 0, 200));
  }
}

void draw_speed_bar(cv::Mat& img, const Frame& f, const SpeedColours& colour) {
  const int bar_x = f.w - f.right + 40, bar_top = f.top + 20, bar_h = std::min(300, f.h - f.top - f.bottom - 40);
  if (bar_h < 20) return;
  for (int i = 0; i < bar_h; ++i) {
    cv::line(img, {bar_x, bar_top + bar_h - i}, {bar_x + 20, bar_top + bar_h - i}, colour(colour.vmax() * i / bar_h), 1);
  }
  text(img, "speed", {bar_x - 10, bar_top - 22}, 0.45, kAxis);
  text(img, "(m/s)", {bar_x - 10, bar_top - 6}, 0.45, kAxis);
  for (int k = 0; k <= 4; ++k) {
    text(img, fmt::format("{:.1f}", colour.vmax() * k / 4), {bar_x + 26, bar_top + bar_h - k * bar_h / 4 + 5}, 0.4, kAxis);
  }
}

}  // namespace

cv::Mat plot_track(const navigation::Corridor* corridor, const std::vector<TrackPoint>& track, const TrackPlotOptions& o) {
  Frame f;
  std::vector<std::vector<Eigen::Vector2d>> outlines;
  std::vector<bool> shown;
  if (corridor) {
    outlines = corridor->segment_outlines(12);
    shown = shown_segments(*corridor, o);
    for (std::size_t i = 0; i < outlines.size(); ++i)
      if (shown[i])
        for (const auto& p : outlines[i]) f.grow(p.x(), p.y());
  }
  for (const auto& t : track) f.grow(t.east_m, t.north_m);
  f.fit(o.max_size_px);

  cv::Mat img(f.h, f.w, CV_8UC3, cv::Scalar(255, 255, 255));
  if (corridor) draw_corridor(img, f, *corridor, outlines, shown);
  draw_axes(img, f, o);
  double vmax = 1.0;
  bool by_speed = false;
  for (const auto& t : track) {
    vmax = std::max(vmax, t.speed_mps);
    by_speed = by_speed || !t.colour;
  }
  const SpeedColours colour(std::ceil(vmax));
  draw_track(img, f, track, colour);
  draw_obstacles(img, f, o.obstacles);
  if (by_speed) draw_speed_bar(img, f, colour);
  return img;
}

}  // namespace sleipnir::report
