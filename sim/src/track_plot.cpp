#include "sleipnir/sim/track_plot.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace sleipnir::sim {

double nice_tick_step(double span, int target_ticks) {
  const double raw = span / std::max(target_ticks, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10.0 * mag;
}

cv::Mat plot_track(const navigation::Corridor& corridor, const std::vector<TrackSample>& track, const TrackPlotOptions& o) {
  const auto outlines = corridor.segment_outlines(12);
  const double s_lo = o.from_station_m >= 0 ? o.from_station_m : 0.0;
  const double s_hi = o.to_station_m >= 0 ? o.to_station_m : corridor.length_m();
  auto segment_shown = [&](std::size_t i) {
    return corridor.waypoint_station_m(i + 1) >= s_lo && corridor.waypoint_station_m(i) <= s_hi;
  };

  // Bounds: the shown corridor and the track.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    if (!segment_shown(i)) continue;
    for (const auto& p : outlines[i]) grow(p.x(), p.y());
  }
  for (const auto& t : track) grow(t.east_m, t.north_m);
  const double pad = 0.03 * std::max(x1 - x0, y1 - y0) + 1.0;
  x0 -= pad, x1 += pad, y0 -= pad, y1 += pad;

  const double scale = o.max_size_px / std::max(x1 - x0, y1 - y0);  // px per metre, same on both axes
  const int left = 90, right = 140, top = 70, bottom = 70;
  const int w = int(std::ceil((x1 - x0) * scale)) + left + right;
  const int h = int(std::ceil((y1 - y0) * scale)) + top + bottom;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x, double y) {
    return cv::Point(int(std::lround(left + (x - x0) * scale)), int(std::lround(top + (y1 - y) * scale)));
  };

  // Corridor: the union of the segments' capsules, filled.
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    if (!segment_shown(i)) continue;
    std::vector<cv::Point> poly;
    for (const auto& p : outlines[i]) poly.push_back(px(p.x(), p.y()));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(200, 235, 250), cv::LINE_AA);
  }
  for (std::size_t i = 0; i < outlines.size(); ++i) {
    if (!segment_shown(i)) continue;
    cv::line(img, px(corridor.waypoint_enu(i).x(), corridor.waypoint_enu(i).y()),
             px(corridor.waypoint_enu(i + 1).x(), corridor.waypoint_enu(i + 1).y()), cv::Scalar(140, 140, 140), 1,
             cv::LINE_AA);
    cv::circle(img, px(corridor.waypoint_enu(i).x(), corridor.waypoint_enu(i).y()), 3, cv::Scalar(120, 120, 120), -1,
               cv::LINE_AA);
  }

  // Grid and axes with metre labels.
  // Tick steps per axis, so that a long thin route still gets a few ticks across.
  const double span_x = x1 - x0, span_y = y1 - y0;
  const double step_x = nice_tick_step(span_x, std::max(3, int(8 * span_x / std::max(span_x, span_y))));
  const double step_y = nice_tick_step(span_y, std::max(3, int(8 * span_y / std::max(span_x, span_y))));
  const cv::Scalar axis(60, 60, 60), grid(225, 225, 225);
  auto label = [](double v) { return fmt::format("{:g}", std::abs(v) < 1e-9 ? 0.0 : v); };
  for (double x = std::ceil(x0 / step_x) * step_x; x <= x1; x += step_x) {
    cv::line(img, px(x, y0), px(x, y1), grid, 1);
    const auto p = px(x, y0);
    cv::putText(img, label(x), {p.x - 15, p.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y0 / step_y) * step_y; y <= y1; y += step_y) {
    cv::line(img, px(x0, y), px(x1, y), grid, 1);
    const auto p = px(x0, y);
    cv::putText(img, label(y), {p.x - 70, p.y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  }
  cv::rectangle(img, px(x0, y1), px(x1, y0), axis, 1);
  cv::putText(img, "east (m)", {left + (w - left - right) / 2 - 30, h - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, axis, 1,
              cv::LINE_AA);
  cv::putText(img, "north (m)", {8, top - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.55, axis, 1, cv::LINE_AA);
  if (!o.title.empty()) {
    cv::putText(img, o.title, {left, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }

  for (const auto& ob : o.obstacles) {
    cv::circle(img, px(ob.centre_enu_m.x(), ob.centre_enu_m.y()), std::max(2, int(ob.radius_m * scale)),
               cv::Scalar(40, 40, 40), -1, cv::LINE_AA);
  }

  // The track, coloured by speed (turbo colour map), with a colour bar.
  double vmax = 1.0;
  for (const auto& t : track) vmax = std::max(vmax, t.speed_mps);
  vmax = std::ceil(vmax);
  cv::Mat lut(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) lut.at<uchar>(0, i) = uchar(i);
  cv::Mat colours;
  cv::applyColorMap(lut, colours, cv::COLORMAP_TURBO);
  auto colour = [&](double v) {
    const int i = std::clamp(int(v / vmax * 255.0), 0, 255);
    const auto c = colours.at<cv::Vec3b>(0, i);
    return cv::Scalar(c[0], c[1], c[2]);
  };
  for (std::size_t i = 1; i < track.size(); ++i) {
    cv::line(img, px(track[i - 1].east_m, track[i - 1].north_m), px(track[i].east_m, track[i].north_m),
             colour(track[i].speed_mps), 2, cv::LINE_AA);
  }
  for (std::size_t i = 1; i < track.size(); ++i) {
    if (track[i - 1].inside && !track[i].inside) {
      const auto p = px(track[i].east_m, track[i].north_m);
      cv::drawMarker(img, p, cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 14, 2);
    }
  }
  if (!track.empty()) {
    cv::drawMarker(img, px(track.front().east_m, track.front().north_m), cv::Scalar(0, 160, 0), cv::MARKER_TRIANGLE_UP, 14, 2);
    cv::drawMarker(img, px(track.back().east_m, track.back().north_m), cv::Scalar(0, 0, 0), cv::MARKER_SQUARE, 12, 2);
  }
  // Obstacles again on top of the track: true size is a few pixels on a long course, so a ring and a label.
  for (const auto& ob : o.obstacles) {
    const cv::Point c = px(ob.centre_enu_m.x(), ob.centre_enu_m.y());
    cv::circle(img, c, std::max(2, int(ob.radius_m * scale)), cv::Scalar(40, 40, 40), -1, cv::LINE_AA);
    cv::circle(img, c, std::max(9, int(ob.radius_m * scale) + 6), cv::Scalar(200, 0, 200), 2, cv::LINE_AA);
    if (!ob.label.empty()) {
      cv::putText(img, ob.label, c + cv::Point(12, -10), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(200, 0, 200), 1,
                  cv::LINE_AA);
    }
  }
  const int bar_x = w - right + 40, bar_top = top + 20, bar_h = std::min(300, h - top - bottom - 40);
  for (int i = 0; i < bar_h; ++i) {
    cv::line(img, {bar_x, bar_top + bar_h - i}, {bar_x + 20, bar_top + bar_h - i}, colour(vmax * i / bar_h), 1);
  }
  cv::putText(img, "speed", {bar_x - 10, bar_top - 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  cv::putText(img, "(m/s)", {bar_x - 10, bar_top - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  for (int k = 0; k <= 4; ++k) {
    const int y = bar_top + bar_h - k * bar_h / 4;
    cv::putText(img, fmt::format("{:.1f}", vmax * k / 4), {bar_x + 26, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.4, axis, 1,
                cv::LINE_AA);
  }
  return img;
}

}  // namespace sleipnir::sim
