#include "sleipnir/report/actuator_plot.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

#include <opencv2/imgproc.hpp>

namespace sleipnir::report {

namespace {
cv::Scalar mode_colour(drivers::EcuMode m) {
  switch (m) {
    case drivers::EcuMode::kActive: return {255, 255, 255};
    case drivers::EcuMode::kFault: return {215, 215, 255};     // red tint
    case drivers::EcuMode::kPaused: return {190, 245, 255};    // yellow tint
    case drivers::EcuMode::kDisabled: return {215, 215, 215};  // grey
    case drivers::EcuMode::kStandby: return {250, 235, 215};   // blue tint
  }
  return {255, 255, 255};
}
}  // namespace

cv::Mat plot_actuator_trace(const ActuatorTrace& d, int width_px) {
  const int left = 90, right = 30, top = 60, panel_h = 190, gap = 30, bottom = 60;
  const int panels = 3;
  const int h = top + panels * panel_h + (panels - 1) * gap + bottom;
  cv::Mat img(h, width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  if (d.samples.empty()) return img;
  const double t0 = d.samples.front().t_s, t1 = d.samples.back().t_s;
  const int plot_w = width_px - left - right;
  auto xpx = [&](double t) { return left + int(std::lround((t - t0) / (t1 - t0) * plot_w)); };
  const cv::Scalar axis(60, 60, 60), grid(225, 225, 225), cmd(160, 160, 160), meas(180, 90, 0);
  struct Panel {
    const char* name;
    double lo, hi;
  };
  const Panel defs[panels] = {{"steering (rad)", -0.5, 0.5}, {"throttle (0..1)", 0.0, 1.0}, {"brake (0..1)", 0.0, 1.0}};
  for (int p = 0; p < panels; ++p) {
    const int y_top = top + p * (panel_h + gap), y_bot = y_top + panel_h;
    auto ypx = [&](double v) { return y_bot - int(std::lround((v - defs[p].lo) / (defs[p].hi - defs[p].lo) * panel_h)); };
    // mode background
    for (std::size_t i = 1; i < d.samples.size(); ++i) {
      cv::rectangle(img, {xpx(d.samples[i - 1].t_s), y_top}, {xpx(d.samples[i].t_s), y_bot}, mode_colour(d.samples[i].mode),
                    cv::FILLED);
    }
    for (int k = 0; k <= 4; ++k) {
      const double v = defs[p].lo + (defs[p].hi - defs[p].lo) * k / 4.0;
      cv::line(img, {left, ypx(v)}, {left + plot_w, ypx(v)}, grid, 1);
      char b[16];
      std::snprintf(b, sizeof b, "%.2f", v);
      cv::putText(img, b, {left - 55, ypx(v) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
    }
    for (std::size_t i = 1; i < d.samples.size(); ++i) {
      const auto& a = d.samples[i - 1];
      const auto& b = d.samples[i];
      const double ca[] = {a.steering_cmd_rad, a.throttle_cmd, a.brake_cmd};
      const double cb[] = {b.steering_cmd_rad, b.throttle_cmd, b.brake_cmd};
      const double ma[] = {a.steering_rad, a.throttle, a.brake};
      const double mb[] = {b.steering_rad, b.throttle, b.brake};
      cv::line(img, {xpx(a.t_s), ypx(ca[p])}, {xpx(b.t_s), ypx(cb[p])}, cmd, 1, cv::LINE_AA);
      cv::line(img, {xpx(a.t_s), ypx(ma[p])}, {xpx(b.t_s), ypx(mb[p])}, meas, 2, cv::LINE_AA);
    }
    cv::rectangle(img, {left, y_top}, {left + plot_w, y_bot}, axis, 1);
    cv::putText(img, defs[p].name, {left + 6, y_top + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, axis, 1, cv::LINE_AA);
    for (std::size_t k = 0; k < d.events.size(); ++k) {
      const auto& e = d.events[k];
      cv::line(img, {xpx(e.t_s), y_top}, {xpx(e.t_s), y_bot}, e.expects_stop ? cv::Scalar(0, 0, 200) : cv::Scalar(0, 140, 0), 1);
      if (p == 0) {
        cv::putText(img, e.what, {xpx(e.t_s) + 3, y_top + 34 + 14 * int(k % 3)},
                    cv::FONT_HERSHEY_SIMPLEX, 0.38, e.expects_stop ? cv::Scalar(0, 0, 170) : cv::Scalar(0, 110, 0), 1,
                    cv::LINE_AA);
      }
    }
  }
  const int y_axis = top + panels * panel_h + (panels - 1) * gap;
  for (int s = int(std::ceil(t0)); s <= int(std::floor(t1)); ++s) {
    cv::putText(img, std::to_string(s), {xpx(s) - 4, y_axis + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1, cv::LINE_AA);
  }
  cv::putText(img, "time (s, simulated clock)", {left + plot_w / 2 - 90, y_axis + 42}, cv::FONT_HERSHEY_SIMPLEX, 0.5, axis,
              1, cv::LINE_AA);
  cv::putText(img, d.title + ": commanded (grey) vs measured (blue); background = ECU mode", {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  // legend
  const std::pair<const char*, drivers::EcuMode> legend[] = {{"ACTIVE", drivers::EcuMode::kActive},
                                                     {"FAULT", drivers::EcuMode::kFault},
                                                     {"PAUSED", drivers::EcuMode::kPaused},
                                                     {"DISABLED", drivers::EcuMode::kDisabled}};
  int lx = left;
  for (const auto& [name, m] : legend) {
    cv::rectangle(img, {lx, 34}, {lx + 14, 48}, mode_colour(m), cv::FILLED);
    cv::rectangle(img, {lx, 34}, {lx + 14, 48}, axis, 1);
    cv::putText(img, name, {lx + 18, 46}, cv::FONT_HERSHEY_SIMPLEX, 0.42, axis, 1, cv::LINE_AA);
    lx += 110;
  }
  return img;
}

}  // namespace sleipnir::report
