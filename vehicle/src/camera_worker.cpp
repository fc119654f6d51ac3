#include "sleipnir/vehicle/camera_worker.hpp"

#include <chrono>
#include <utility>

#include "sleipnir/core/error.hpp"

namespace sleipnir::vehicle {

void FrameMailbox::put(control::FrameResult frame) {
  std::lock_guard lock(mutex_);
  if (frame_) ++counts_.dropped;
  frame_ = std::move(frame);
  ++counts_.captured;
}

void FrameMailbox::capture_failed(std::string error) {
  std::lock_guard lock(mutex_);
  ++counts_.errors;
  counts_.last_error = std::move(error);
}

void FrameMailbox::end(std::string why) {
  std::lock_guard lock(mutex_);
  if (counts_.ended.empty()) counts_.ended = std::move(why);
}

std::optional<control::FrameResult> FrameMailbox::take() {
  std::lock_guard lock(mutex_);
  std::optional<control::FrameResult> out;
  out.swap(frame_);
  return out;
}

FrameMailbox::Counts FrameMailbox::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

CameraWorker::CameraWorker(drivers::CameraSource& camera, const perception::RigInput& rig,
                           control::StereoFrontEnd front_end, FrameMailbox& mailbox, record::LogWriter* log)
    : camera_(camera), rig_(rig), front_end_(std::move(front_end)), mailbox_(mailbox), log_(log) {
  thread_ = std::thread([this] { run(); });
}

CameraWorker::~CameraWorker() { stop(); }

void CameraWorker::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void CameraWorker::run() {
  drivers::CapturedFrame f;
  while (!stop_.load()) {
    const auto st = camera_.grab(f, 0.2);
    if (st == drivers::CameraStatus::kTimeout) continue;
    if (st == drivers::CameraStatus::kEnd) {
      mailbox_.end(camera_.name() + ": no more frames");
      return;
    }
    if (st == drivers::CameraStatus::kError) {  // counted; the supervisor's camera watchdog decides
      mailbox_.capture_failed(camera_.last_error());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    try {
      cv::Mat reference, other;
      rig_.rectify(f.image, f.second, reference, other, f.name);
      auto r = front_end_.process(reference, other, f.t_s, mailbox_.speed());
      if (log_) log_->camera_frame(f.t_s, reference, other);
      mailbox_.put(std::move(r));
    } catch (const core::InputError& e) {  // a capture the rig cannot use: the camera is as good as gone
      mailbox_.end(e.what());
      return;
    }
  }
}

}  // namespace sleipnir::vehicle
