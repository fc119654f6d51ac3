#include "sleipnir/report/fault_timeline.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "sleipnir/report/track_plot.hpp"

namespace sleipnir::report {

namespace {

using control::SupervisorState;

cv::Scalar state_colour(SupervisorState s) {  // BGR
  switch (s) {
    case SupervisorState::kRunning: return {120, 200, 120};
    case SupervisorState::kDegraded: return {90, 210, 240};
    case SupervisorState::kStopping: return {60, 150, 250};
    case SupervisorState::kStopped: return {80, 80, 220};
    case SupervisorState::kDisabled: return {110, 40, 110};
  }
  return {0, 0, 0};
}

cv::Scalar fault_colour(FaultInput input) {  // BGR
  switch (input) {
    case FaultInput::kGps: return {235, 200, 160};     // blue
    case FaultInput::kCamera: return {230, 180, 230};  // violet
    case FaultInput::kCan: return {190, 225, 190};     // green: CAN and the ECU
    case FaultInput::kEstop: return {120, 120, 120};   // e-stop instants
  }
  return {120, 120, 120};
}

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale, const cv::Scalar& c) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat plot_fault_timeline(const FaultTimeline& r, int width_px) {
  const int w = std::max(600, width_px), h = 600;
  const int left = 70, right = w - 20, top = 90, bottom = h - 150;  // speed plot area
  const int strip_top = h - 100, strip_bottom = h - 75;             // supervisor states
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));

  const double t_end = std::max(1.0, r.end_s);
  double v_max = 1.0;
  for (const auto& [t, v] : r.speed_mps) v_max = std::max(v_max, v);
  v_max = std::ceil(v_max + 0.5);
  auto X = [&](double t) { return int(std::lround(left + (right - left) * std::clamp(t / t_end, 0.0, 1.0))); };
  auto Y = [&](double v) { return int(std::lround(bottom - (bottom - top) * std::clamp(v / v_max, 0.0, 1.0))); };

  // Fault windows behind everything, instants as lines; names above the plot, staggered.
  const cv::Scalar axis(60, 60, 60), grid(225, 225, 225);
  for (std::size_t i = 0; i < r.faults.size(); ++i) {
    const auto& f = r.faults[i];
    const int x0 = X(f.at_s);
    const int label_y = top - 8 - 14 * int(i % 3);
    if (!f.end_s) {
      cv::line(img, {x0, top}, {x0, bottom}, fault_colour(f.input), 2);
    } else {
      const int x1 = X(std::isfinite(*f.end_s) ? *f.end_s : t_end);
      cv::rectangle(img, {x0, top}, {std::max(x0 + 2, x1), bottom}, fault_colour(f.input), cv::FILLED);
    }
    const std::string& name = f.name;
    int base = 0;
    const int tw = cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &base).width;
    text(img, name, {std::min(x0 + 2, right - tw), label_y}, 0.4, axis);
  }

  // Axes and grid.
  const double t_step = nice_tick_step(t_end, 12), v_step = nice_tick_step(v_max, 5);
  for (double t = 0.0; t <= t_end + 1e-9; t += t_step) {
    cv::line(img, {X(t), top}, {X(t), bottom}, grid, 1);
    text(img, fmt::format("{:g}", t), {X(t) - 8, bottom + 18}, 0.45, axis);
  }
  for (double v = 0.0; v <= v_max + 1e-9; v += v_step) {
    cv::line(img, {left, Y(v)}, {right, Y(v)}, grid, 1);
    text(img, fmt::format("{:g}", v), {left - 30, Y(v) + 5}, 0.45, axis);
  }
  cv::rectangle(img, {left, top}, {right, bottom}, axis, 1);
  text(img, "time (s)", {(left + right) / 2 - 30, bottom + 38}, 0.5, axis);
  text(img, "m/s", {left - 40, top - 8}, 0.5, axis);

  // The true speed.
  std::vector<cv::Point> line;
  for (const auto& [t, v] : r.speed_mps) line.emplace_back(X(t), Y(v));
  if (line.size() > 1) cv::polylines(img, line, false, cv::Scalar(30, 30, 30), 2, cv::LINE_AA);

  // Each fault's response: stop command, standstill, deadline.
  for (const auto& f : r.faults) {
    const double t0 = f.at_s;
    if (f.stop_deadline_s) {
      const int xd = X(t0 + *f.stop_deadline_s);
      cv::line(img, {xd, bottom - 12}, {xd, bottom}, cv::Scalar(0, 0, 200), 2);
    }
    if (f.stop_command_after_s) {
      const int x = X(t0 + *f.stop_command_after_s), y = Y(f.speed_at_fault_mps) - 6;
      const std::vector<cv::Point> tri{{x - 6, y - 10}, {x + 6, y - 10}, {x, y}};
      cv::fillConvexPoly(img, tri, cv::Scalar(0, 100, 230), cv::LINE_AA);
    }
    if (f.stopped_after_s) cv::circle(img, {X(t0 + *f.stopped_after_s), Y(0.0)}, 5, cv::Scalar(0, 0, 200), cv::FILLED, cv::LINE_AA);
  }

  // The supervisor's states over time, from its log.
  SupervisorState state = SupervisorState::kStopped;
  double since = 0.0;
  auto band = [&](double until) {
    cv::rectangle(img, {X(since), strip_top}, {std::max(X(since) + 1, X(until)), strip_bottom}, state_colour(state), cv::FILLED);
  };
  for (const auto& e : r.supervisor_log) {
    band(e.t_s);
    state = e.to;
    since = e.t_s;
  }
  band(t_end);
  cv::rectangle(img, {left, strip_top}, {right, strip_bottom}, axis, 1);
  text(img, "supervisor", {5, strip_bottom - 7}, 0.45, axis);
  int lx = left;
  for (auto st : {SupervisorState::kRunning, SupervisorState::kDegraded, SupervisorState::kStopping, SupervisorState::kStopped,
                  SupervisorState::kDisabled}) {
    cv::rectangle(img, {lx, h - 50}, {lx + 18, h - 36}, state_colour(st), cv::FILLED);
    text(img, control::to_string(st), {lx + 24, h - 38}, 0.45, axis);
    lx += 120;
  }
  lx += 30;
  const std::vector<cv::Point> tri{{lx, h - 50}, {lx + 12, h - 50}, {lx + 6, h - 38}};
  cv::fillConvexPoly(img, tri, cv::Scalar(0, 100, 230), cv::LINE_AA);
  text(img, "stop command", {lx + 18, h - 38}, 0.45, axis);
  cv::circle(img, {lx + 150, h - 43}, 5, cv::Scalar(0, 0, 200), cv::FILLED, cv::LINE_AA);
  text(img, "stood", {lx + 160, h - 38}, 0.45, axis);
  cv::line(img, {lx + 225, h - 50}, {lx + 225, h - 36}, cv::Scalar(0, 0, 200), 2);
  text(img, "stop deadline", {lx + 232, h - 38}, 0.45, axis);

  text(img, r.caption, {left, 24}, 0.6, cv::Scalar(0, 0, 0));
  return img;
}

}  // namespace sleipnir::report
