#include "sleipnir/drivers/camera.hpp"

#include <algorithm>
#include <chrono>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::drivers {

namespace fs = std::filesystem;

const core::ParamTable<CameraOptions>& CameraOptions::params() {
  using O = CameraOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(source), "none, device:N, device:N+M (two cameras), /dev/videoN or folder:DIR")
      .add(SLEIPNIR_PARAM(rate_hz), "Hz", 0.5, 120.0, "frames per second asked of a device; pace of a folder without frames.csv")
      .add(SLEIPNIR_PARAM(width_px), "px", 16, 8192, "frame width asked of a capture device")
      .add(SLEIPNIR_PARAM(height_px), "px", 16, 8192, "frame height asked of a capture device");
  return t;
}

namespace {

cv::Mat to_grey(const cv::Mat& m) {
  if (m.channels() == 1) return m;
  cv::Mat g;
  cv::cvtColor(m, g, m.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

/// Waits on `clock` until due_s, at most timeout_s of wall time; false on timeout.
bool wait_until(const core::Clock& clock, double due_s, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::max(0.0, timeout_s));
  for (;;) {
    const double left_s = due_s - clock.now_s();
    if (left_s <= 0.0) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::clamp(left_s, 0.0002, 0.005)));
  }
}

/// A folder of frames, played in real time.
class FolderCamera final : public CameraSource {
 public:
  FolderCamera(const std::string& spec, const fs::path& dir, double rate_hz, const core::Clock& clock)
      : spec_(spec), dir_(dir), clock_(clock) {
    if (!fs::is_directory(dir)) throw core::InputError(spec, "", "'" + dir.string() + "' is not a folder");
    const fs::path csv = dir / "frames.csv";
    if (fs::exists(csv)) {
      read_index(csv);
      images_ = dir / "frames";
    } else {
      for (const auto& e : fs::directory_iterator(dir)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        if (e.is_regular_file() && (ext == ".png" || ext == ".pgm" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm")) {
          frames_.push_back({0.0, e.path().filename().string(), {}});
        }
      }
      std::sort(frames_.begin(), frames_.end(), [](const Entry& a, const Entry& b) { return a.left < b.left; });
      for (std::size_t i = 0; i < frames_.size(); ++i) frames_[i].t_s = double(i) / rate_hz;
      images_ = dir;
    }
    if (frames_.empty()) throw core::InputError(spec, "", "'" + dir.string() + "' holds no frames (.png, .pgm, .jpg)");
  }

  CameraStatus grab(CapturedFrame& out, double timeout_s) override {
    if (next_ >= frames_.size()) return CameraStatus::kEnd;
    if (start_s_ < 0.0) start_s_ = clock_.now_s();
    const Entry& e = frames_[next_];
    // The frame is captured when it is due: that is its stamp, before any decoding, and also
    // when this grab comes late (a device's buffered frame keeps its own capture time too).
    const double due_s = start_s_ + e.t_s - frames_.front().t_s;
    if (!wait_until(clock_, due_s, timeout_s)) return CameraStatus::kTimeout;
    ++next_;
    out.t_s = due_s;
    out.image = read(e.left);
    out.second = e.right.empty() ? cv::Mat() : read(e.right);
    if (out.image.empty() || (!e.right.empty() && out.second.empty())) return CameraStatus::kError;
    out.name = (images_ / e.left).string();
    return CameraStatus::kOk;
  }
  std::string name() const override { return spec_; }
  std::string last_error() const override { return error_; }
  bool pairs() const override { return !frames_.front().right.empty(); }

 private:
  struct Entry {
    double t_s;
    std::string left, right;
  };

  void read_index(const fs::path& csv) {
    std::ifstream in(csv);
    std::string line;
    std::size_t n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (n == 1) {
        if (line != "t_s,left,right") throw core::InputError::at_line(csv.string(), n, "expected the header t_s,left,right");
        continue;
      }
      if (line.empty()) continue;
      const auto c1 = line.find(','), c2 = c1 == std::string::npos ? c1 : line.find(',', c1 + 1);
      Entry e{};
      const char* end = line.data() + (c1 == std::string::npos ? line.size() : c1);
      const auto [p, ec] = std::from_chars(line.data(), end, e.t_s);
      if (c2 == std::string::npos || ec != std::errc() || p != end || c2 == c1 + 1) {
        throw core::InputError::at_line(csv.string(), n, "expected t_s,left,right with a time in seconds and a file name");
      }
      if (!frames_.empty() && e.t_s < frames_.back().t_s) {
        throw core::InputError::at_line(csv.string(), n, fmt::format("time {} s goes back from {} s", e.t_s, frames_.back().t_s));
      }
      e.left = line.substr(c1 + 1, c2 - c1 - 1);
      e.right = line.substr(c2 + 1);
      if (!frames_.empty() && e.right.empty() != frames_.front().right.empty()) {
        throw core::InputError::at_line(csv.string(), n, "every frame is a pair or none is");
      }
      frames_.push_back(e);
    }
  }

  cv::Mat read(const std::string& file) {
    const fs::path p = images_ / file;
    cv::Mat m = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
    if (m.empty()) error_ = p.string() + ": cannot read the image";
    return m;
  }

  std::string spec_;
  fs::path dir_, images_;
  const core::Clock& clock_;
  std::vector<Entry> frames_;
  std::size_t next_ = 0;
  double start_s_ = -1.0;
  std::string error_;
};

/// One or two V4L2 capture devices.
class DeviceCamera final : public CameraSource {
 public:
  DeviceCamera(const std::string& spec, const std::vector<std::string>& devices, const CameraOptions& o,
               const core::Clock& clock)
      : spec_(spec), clock_(clock) {
    for (const auto& d : devices) {
      auto cap = std::make_unique<cv::VideoCapture>();
      int index = -1;
      const auto [p, ec] = std::from_chars(d.data(), d.data() + d.size(), index);
      const bool numeric = ec == std::errc() && p == d.data() + d.size();
      const bool opened = numeric ? cap->open(index, cv::CAP_V4L2) : cap->open(d, cv::CAP_V4L2);
      if (!opened) throw core::InputError(spec, "", "cannot open the capture device '" + d + "'");
      cap->set(cv::CAP_PROP_FRAME_WIDTH, o.width_px);
      cap->set(cv::CAP_PROP_FRAME_HEIGHT, o.height_px);
      cap->set(cv::CAP_PROP_FPS, o.rate_hz);
      caps_.push_back(std::move(cap));
    }
  }

  CameraStatus grab(CapturedFrame& out, double /*timeout_s: V4L2 waits for its own frame period*/) override {
    for (auto& c : caps_) {
      if (!c->grab()) {
        error_ = spec_ + ": the device returned no frame";
        return CameraStatus::kError;
      }
    }
    out.t_s = clock_.now_s();
    cv::Mat a, b;
    if (!caps_[0]->retrieve(a) || a.empty() || (caps_.size() > 1 && (!caps_[1]->retrieve(b) || b.empty()))) {
      error_ = spec_ + ": the frame would not decode";
      return CameraStatus::kError;
    }
    out.image = to_grey(a);
    out.second = b.empty() ? cv::Mat() : to_grey(b);
    out.name = fmt::format("{} frame {}", spec_, frames_++);
    return CameraStatus::kOk;
  }
  std::string name() const override { return spec_; }
  std::string last_error() const override { return error_; }
  bool pairs() const override { return caps_.size() == 2; }

 private:
  std::string spec_;
  const core::Clock& clock_;
  std::vector<std::unique_ptr<cv::VideoCapture>> caps_;
  std::uint64_t frames_ = 0;
  std::string error_;
};

}  // namespace

std::unique_ptr<CameraSource> open_camera(const CameraOptions& o, const core::Clock& clock) {
  CameraOptions::params().validate(o, "camera", "");
  const std::string& s = o.source;
  if (s == "none") return nullptr;
  if (s.rfind("folder:", 0) == 0) {
    if (s.size() == 7) throw core::InputError("camera.source", "", "'folder:' needs a folder, e.g. folder:logs/run1");
    return std::make_unique<FolderCamera>(s, s.substr(7), o.rate_hz, clock);
  }
  if (s.rfind("/dev/", 0) == 0) return std::make_unique<DeviceCamera>(s, std::vector<std::string>{s}, o, clock);
  if (s.rfind("device:", 0) == 0) {
    const std::string rest = s.substr(7);
    std::vector<std::string> devices;
    const auto plus = rest.find('+');
    devices.push_back(rest.substr(0, plus));
    if (plus != std::string::npos) devices.push_back(rest.substr(plus + 1));
    for (const auto& d : devices) {
      if (d.empty() || !std::all_of(d.begin(), d.end(), [](unsigned char c) { return std::isdigit(c); })) {
        throw core::InputError("camera.source", "", "'" + s + "': expected device:N or device:N+M with device numbers");
      }
    }
    return std::make_unique<DeviceCamera>(s, devices, o, clock);
  }
  throw core::InputError("camera.source", "", "'" + s + "' is not none, device:N, device:N+M, /dev/videoN or folder:DIR");
}

}  // namespace sleipnir::drivers
