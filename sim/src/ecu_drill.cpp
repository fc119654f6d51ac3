#include "sleipnir/sim/ecu_drill.hpp"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "sleipnir/drivers/memory_can_bus.hpp"

namespace sleipnir::sim {

using namespace sleipnir::drivers;

EcuDrillResult run_ecu_drill(const AtvProtocol& protocol, const ActuatorEcuOptions& options) {
  EcuDrillResult r;
  core::SimClock clock;
  MemoryCanNetwork net(clock);
  auto ecu_node = net.attach("ecu"), computer = net.attach("computer"), estop = net.attach("estop"),
       logger = net.attach("logger");
  ActuatorEcu ecu(protocol, *ecu_node, options);
  AtvCommandEncoder enc(protocol), estop_enc(protocol);

  // The script, in milliseconds.
  struct Step {
    long ms;
    const char* what;
    bool stop;
  };
  const Step script[] = {{1500, "steering command stops", true}, {2300, "commands back + fault reset", false},
                         {3300, "corrupt checksum", true},       {4000, "fault reset", false},
                         {5000, "e-stop PAUSE", true},           {5800, "e-stop RUN", false},
                         {6600, "heartbeat stops", true},        {7200, "heartbeat back + fault reset", false},
                         {8000, "e-stop DISABLE", true}};
  for (const auto& s : script) r.events.push_back(EcuDrillEvent{double(s.ms) * 1e-3, s.what, s.stop});

  bool steering_on = true, heartbeat_on = true;
  long reset_until_ms = -1;  // the heartbeat asks for a fault reset until then
  EstopState estop_state = EstopState::run;
  std::size_t next_event = 0;
  CanFrame f;
  for (long ms = 0; ms <= 9000; ++ms) {
    const double t = double(ms) * 1e-3;
    clock.set(t);
    while (next_event < std::size(script) && script[next_event].ms == ms) {
      switch (next_event) {
        case 0: steering_on = false; break;
        case 1: steering_on = true, reset_until_ms = ms + 60; break;
        case 2: {  // one throttle frame with a flipped bit
          enc.encode(ThrottleCommand{0.4}, f);
          f.data[0] ^= 0x04;
          computer->send(f);
          break;
        }
        case 3: reset_until_ms = ms + 60; break;
        case 4: estop_state = EstopState::pause; break;
        case 5: estop_state = EstopState::run; break;
        case 6: heartbeat_on = false; break;
        case 7: heartbeat_on = true, reset_until_ms = ms + 60; break;
        case 8: estop_state = EstopState::disable; break;
      }
      ++next_event;
    }
    const double steer = 0.35 * std::sin(2.0 * t);
    const double throttle = 0.4, brake = 0.0;
    if (ms % 20 == 0) {
      if (heartbeat_on) enc.encode(Heartbeat{true, ms < reset_until_ms}, f), computer->send(f);
      if (steering_on) enc.encode(SteeringCommand{steer}, f), computer->send(f);
      enc.encode(ThrottleCommand{throttle}, f), computer->send(f);
      enc.encode(BrakeCommand{brake}, f), computer->send(f);
    }
    if (ms % 100 == 0) estop_enc.encode(EstopStatus{estop_state}, f), estop->send(f);
    ecu.step(t);
    while (logger->receive(f, 0.0) == CanStatus::ok) r.frames.push_back(f);
    if (ms % 5 == 0) r.samples.push_back({t, steer, throttle, brake, ecu.measured(), ecu.mode()});
    // Event timings: the first step after each stopping event where the ECU is stopping, and
    // where the brake reaches 90 % of its target with the throttle closed.
    for (auto& e : r.events) {
      if (!e.expects_stop || t < e.t_s) continue;
      const bool stopping = ecu.mode() == EcuMode::fault || ecu.mode() == EcuMode::paused || ecu.mode() == EcuMode::disabled;
      if (e.detect_s < 0 && stopping) e.detect_s = t - e.t_s;
      const double target = ecu.mode() == EcuMode::paused ? options.hold_brake : options.fault_brake;
      if (e.detect_s >= 0 && e.brake90_s < 0 && ecu.measured().brake >= 0.9 * target && ecu.measured().throttle <= 0.02) {
        e.brake90_s = t - e.t_s;
      }
    }
  }
  return r;
}

namespace {
cv::Scalar mode_colour(EcuMode m) {
  switch (m) {
    case EcuMode::active: return {255, 255, 255};
    case EcuMode::fault: return {215, 215, 255};     // red tint
    case EcuMode::paused: return {190, 245, 255};    // yellow tint
    case EcuMode::disabled: return {215, 215, 215};  // grey
    case EcuMode::standby: return {250, 235, 215};   // blue tint
  }
  return {255, 255, 255};
}
}  // namespace

cv::Mat plot_ecu_drill(const EcuDrillResult& d, int width_px) {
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
      const double ma[] = {a.measured.steering_angle_rad, a.measured.throttle, a.measured.brake};
      const double mb[] = {b.measured.steering_angle_rad, b.measured.throttle, b.measured.brake};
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
  cv::putText(img, "ATV actuator ECU fail-safe drill: commanded (grey) vs measured (blue); background = ECU mode",
              {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  // legend
  const std::pair<const char*, EcuMode> legend[] = {{"ACTIVE", EcuMode::active},
                                                     {"FAULT", EcuMode::fault},
                                                     {"PAUSED", EcuMode::paused},
                                                     {"DISABLED", EcuMode::disabled}};
  int lx = left;
  for (const auto& [name, m] : legend) {
    cv::rectangle(img, {lx, 34}, {lx + 14, 48}, mode_colour(m), cv::FILLED);
    cv::rectangle(img, {lx, 34}, {lx + 14, 48}, axis, 1);
    cv::putText(img, name, {lx + 18, 46}, cv::FONT_HERSHEY_SIMPLEX, 0.42, axis, 1, cv::LINE_AA);
    lx += 110;
  }
  return img;
}

}  // namespace sleipnir::sim
