#pragma once
// Time for every module comes from a Clock it is given: the steady clock on the vehicle,
// a simulated clock in lock-step simulation and replay. Nothing reads the wall clock directly.

#include <atomic>
#include <chrono>

namespace sleipnir::core {

/// Seconds since an arbitrary epoch that is fixed for the clock's lifetime.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now_s() const = 0;
};

/// The vehicle's clock: std::chrono::steady_clock, zero when constructed, in whole microseconds
/// (the resolution of the logs: a time read here is written and read back exactly, so a replay
/// runs the stack on the very times the vehicle saw).
class SteadyClock final : public Clock {
 public:
  SteadyClock() : start_(std::chrono::steady_clock::now()) {}
  double now_s() const override {
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start_);
    return double(us.count()) / 1e6;
  }
  /// Where this clock's zero lies on the system's CLOCK_MONOTONIC, seconds: two processes on one
  /// machine put their times on a common axis with it.
  double origin_monotonic_s() const {
    return std::chrono::duration<double>(start_.time_since_epoch()).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// The simulator's clock: it moves only when the simulation advances it.
class SimClock final : public Clock {
 public:
  explicit SimClock(double start_s = 0.0) : t_s_(start_s) {}
  double now_s() const override { return t_s_.load(std::memory_order_acquire); }
  void advance(double dt_s) { set(now_s() + dt_s); }
  void set(double t_s) { t_s_.store(t_s, std::memory_order_release); }

 private:
  std::atomic<double> t_s_;
};

}  // namespace sleipnir::core
