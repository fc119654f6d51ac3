#include "sleipnir/record/log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <sstream>
#include <thread>
#include <tuple>

#include <Eigen/Core>
#include <fmt/format.h>
#include <opencv2/core/version.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/build_info.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/drivers/gpsd_capture.hpp"
#include "sleipnir/drivers/recording.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/route_section.hpp"

namespace sleipnir::record {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "sleipnir-log/2";
constexpr const char* kFormatV1 = "sleipnir-log/1";  // manifest written at the end; no checkpoints
constexpr const char* kCheckpointHeader = "t_s,gps_bytes,gps_reads,can_rx,can_tx,frames,control";
constexpr const char* kIndexHeader = "t_s,bytes";
constexpr const char* kFramesHeader = "t_s,left,right";
constexpr const char* kControlHeader = "t_s,steering_angle_rad,throttle,brake,mode";
constexpr const char* kRigFile = "rig.yaml";

std::string errno_text() { return std::strerror(errno); }

// A stream file appended in whole records: what append() is given reaches the file only at
// write_out(), in one piece; sync() puts it on the disk.
class AppendFile {
 public:
  explicit AppendFile(fs::path path) : path_(std::move(path)) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw core::IoError(path_.string(), "cannot create: " + errno_text());
  }
  ~AppendFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  void write(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t w = ::write(fd_, bytes.data(), bytes.size());
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) throw core::IoError(path_.string(), "cannot write: " + (w < 0 ? errno_text() : std::string("short write")));
      bytes.remove_prefix(std::size_t(w));
    }
  }
  void sync() {
    if (::fdatasync(fd_) != 0) throw core::IoError(path_.string(), "cannot sync: " + errno_text());
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  int fd_ = -1;
};

void sync_dir(const fs::path& dir) {
  if (const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

std::string gps_header(int baud) {
  std::ostringstream out;
  drivers::write_gpsd_capture_header(out, "sleipnir GPS recording", baud);
  return out.str();
}

std::size_t count_lines(std::string_view s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double parse_number(const std::string& text, const std::string& source, std::size_t line, const char* what) {
  char* end = nullptr;
  const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
    throw core::InputError(source, std::to_string(line), fmt::format("{} '{}' is not a number", what, text));
  }
  return v;
}

std::uint64_t parse_count(const std::string& text, const std::string& source, std::size_t line, const char* what) {
  const double v = parse_number(text, source, line, what);
  if (v < 0 || v != std::floor(v) || v > 1e15) {
    throw core::InputError(source, std::to_string(line), fmt::format("{} '{}' is not a count", what, text));
  }
  return std::uint64_t(v);
}

// A stream file as it lies on the disk: its whole lines (after the header, for a CSV) and the
// bytes of a last line cut short. A missing file is an empty one: the run stopped before it began.
struct LineFile {
  std::string path;
  std::vector<std::string> lines;
  std::size_t partial_bytes = 0;
  bool exists = false;
};

LineFile read_lines(const fs::path& p, const char* header) {
  LineFile f;
  f.path = p.string();
  if (!fs::exists(p)) return f;
  f.exists = true;
  const std::string text = core::read_text_file(p);
  std::size_t pos = 0;
  bool first = header != nullptr;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      f.partial_bytes = text.size() - pos;
      break;
    }
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (first) {
      first = false;
      if (line != header) throw core::InputError(f.path, "1", fmt::format("expected the header '{}'", header));
      continue;
    }
    f.lines.push_back(std::move(line));
  }
  if (first && f.partial_bytes > 0) f.partial_bytes = 0;  // a header cut short: nothing was recorded
  return f;
}

nlohmann::json rig_json(const control::CameraRig& r) {
  const auto& g = r.geometry;
  const auto& m = r.mount;
  return {{"width_px", g.width_px}, {"height_px", g.height_px}, {"fx_px", g.fx_px}, {"fy_px", g.fy_px},
          {"cx_px", g.cx_px}, {"cy_px", g.cy_px}, {"baseline_m", g.baseline_m}, {"transposed", r.transposed},
          {"mount", {{"x_m", m.x_m}, {"y_m", m.y_m}, {"height_m", m.height_m}, {"pitch_rad", m.pitch_rad},
                     {"yaw_rad", m.yaw_rad}, {"roll_rad", m.roll_rad}}}};
}

nlohmann::json counts_json(const LogCounts& c) {
  return {{"gps_bytes", c.gps_bytes}, {"gps_reads", c.gps_reads}, {"can_rx", c.can_rx},
          {"can_tx", c.can_tx},       {"frames", c.frames},       {"cycles", c.cycles}};
}

template <typename T>
T field(const nlohmann::json& j, const char* key, const std::string& source, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw core::InputError(source, where + key, "missing");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw core::InputError(source, where + key, "has the wrong type");
  }
}

std::string cut_note(const LineFile& f, std::size_t kept, const char* what) {
  const std::size_t more = f.lines.size() - kept;
  if (more == 0 && f.partial_bytes == 0) return "";
  std::string s = fs::path(f.path).filename().string() + ": ";
  if (more > 0) s += fmt::format("{} {} after the checkpoint", more, what);
  if (f.partial_bytes > 0) s += fmt::format("{}{} bytes of a last line cut short", more > 0 ? " and " : "", f.partial_bytes);
  return s + " left out";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The manifest

nlohmann::json LogManifest::to_json() const {
  nlohmann::json route{{"file", "route.rddf"}, {"source", route_source}, {"section", nullptr}};
  if (route_from_station_m && route_distance_m) {
    route["section"] = {{"from_station_m", *route_from_station_m}, {"distance_m", *route_distance_m}};
  }
  nlohmann::json end = nullptr;
  if (end_t_s && end_counts) {
    end = counts_json(*end_counts);
    end["t_s"] = *end_t_s;
    end["clean"] = true;
  }
  nlohmann::json files{{"route", "route.rddf"}, {"gps", "gps.log"}, {"gps_header_bytes", gps_header(gps_baud).size()},
                       {"gps_index", "gps_index.csv"}, {"can_rx", "can_rx.log"}, {"can_tx", "can_tx.log"},
                       {"frames", "frames.csv"}, {"control", "control.csv"}, {"checkpoints", "checkpoints.csv"}};
  if (!rig_file.empty()) files["rig"] = rig_file;
  return {{"format", kFormat},
          {"clock", clock},
          {"seed", seed},
          {"config_yaml", config_yaml},
          {"overrides", overrides},
          {"camera_layout", camera_layout},
          {"rig", rig_json(rig)},
          {"versions", versions},
          {"route", route},
          {"gps_baud", gps_baud},
          {"files", files},
          {"end", end}};
}

LogManifest LogManifest::from_json(const nlohmann::json& j, const std::string& source) {
  const auto format = field<std::string>(j, "format", source, "");
  if (format != kFormat && format != kFormatV1) {
    throw core::InputError(source, "format", fmt::format("not a sleipnir log (expected \"{}\")", kFormat));
  }
  LogManifest m;
  m.clock = field<std::string>(j, "clock", source, "");
  m.seed = field<std::uint32_t>(j, "seed", source, "");
  m.config_yaml = field<std::string>(j, "config_yaml", source, "");
  m.overrides = field<nlohmann::json>(j, "overrides", source, "");
  m.camera_layout = field<std::string>(j, "camera_layout", source, "");
  m.versions = field<nlohmann::json>(j, "versions", source, "");
  const auto rig = field<nlohmann::json>(j, "rig", source, "");
  auto& g = m.rig.geometry;
  g.width_px = field<int>(rig, "width_px", source, "rig.");
  g.height_px = field<int>(rig, "height_px", source, "rig.");
  g.fx_px = field<double>(rig, "fx_px", source, "rig.");
  g.fy_px = field<double>(rig, "fy_px", source, "rig.");
  g.cx_px = field<double>(rig, "cx_px", source, "rig.");
  g.cy_px = field<double>(rig, "cy_px", source, "rig.");
  g.baseline_m = field<double>(rig, "baseline_m", source, "rig.");
  m.rig.transposed = field<bool>(rig, "transposed", source, "rig.");
  const auto mount = field<nlohmann::json>(rig, "mount", source, "rig.");
  auto& mt = m.rig.mount;
  mt.x_m = field<double>(mount, "x_m", source, "rig.mount.");
  mt.y_m = field<double>(mount, "y_m", source, "rig.mount.");
  mt.height_m = field<double>(mount, "height_m", source, "rig.mount.");
  mt.pitch_rad = field<double>(mount, "pitch_rad", source, "rig.mount.");
  mt.yaw_rad = field<double>(mount, "yaw_rad", source, "rig.mount.");
  mt.roll_rad = field<double>(mount, "roll_rad", source, "rig.mount.");
  if (m.camera_layout != "mirror_box" && m.camera_layout != "pair") {
    throw core::InputError(source, "camera_layout", "'" + m.camera_layout + "' is not mirror_box or pair");
  }
  if (format == kFormatV1) return m;  // written at the end of a run: whole, no section, no checkpoints

  m.gps_baud = field<int>(j, "gps_baud", source, "");
  const auto files = field<nlohmann::json>(j, "files", source, "");
  if (files.contains("rig")) {  // a log of raw frames rectified through a calibrated rig (older logs have none)
    m.rig_file = field<std::string>(files, "rig", source, "files.");
    if (m.rig_file.empty() || m.rig_file == ".." || m.rig_file.find('/') != std::string::npos) {
      throw core::InputError(source, "files.rig", "'" + m.rig_file + "' is not a file name in the log folder");
    }
  }
  const auto route = field<nlohmann::json>(j, "route", source, "");
  m.route_source = field<std::string>(route, "source", source, "route.");
  const auto section = field<nlohmann::json>(route, "section", source, "route.");
  if (!section.is_null()) {
    m.route_from_station_m = field<double>(section, "from_station_m", source, "route.section.");
    m.route_distance_m = field<double>(section, "distance_m", source, "route.section.");
  }
  const auto end = field<nlohmann::json>(j, "end", source, "");
  if (!end.is_null()) {
    m.end_t_s = field<double>(end, "t_s", source, "end.");
    LogCounts c;
    c.gps_bytes = field<std::uint64_t>(end, "gps_bytes", source, "end.");
    c.gps_reads = field<std::uint64_t>(end, "gps_reads", source, "end.");
    c.can_rx = field<std::uint64_t>(end, "can_rx", source, "end.");
    c.can_tx = field<std::uint64_t>(end, "can_tx", source, "end.");
    c.frames = field<std::uint64_t>(end, "frames", source, "end.");
    c.cycles = field<std::uint64_t>(end, "cycles", source, "end.");
    m.end_counts = c;
  }
  return m;
}

LogManifest LogManifest::for_run(std::string clock, std::string config_yaml, const control::CameraRig& rig,
                                 std::string camera_layout) {
  LogManifest m;
  m.clock = std::move(clock);
  m.config_yaml = std::move(config_yaml);
  m.rig = rig;
  m.camera_layout = std::move(camera_layout);
  m.versions = build_versions();
  return m;
}

nlohmann::json build_versions() {
  return {{"sleipnir", core::version()},
          {"source", core::source_revision()},
          {"opencv", CV_VERSION},
          {"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
          {"compiler", __VERSION__}};
}

// ---------------------------------------------------------------------------------------------
// The writer

// The records of one write-out: what the streams gained since the last one, up to a cycle's end.
struct Batch {
  double t_s = 0.0;
  std::string gps, gps_index, can_rx, can_tx, frames, control;
};

// The control thread (the taps, control_cycle) and a camera thread fill the buffers; at a cycle's
// end on the flush period they become a Batch, which a writer thread puts on the disk (written,
// synced, then its checkpoint), so a slow disk never holds up a control cycle.
struct LogWriter::Impl {
  fs::path dir;
  LogManifest manifest;
  LogOptions options;
  AppendFile gps, gps_index, can_rx, can_tx, frames, control, checkpoints;
  // What the taps and the cycles wrote since the last write-out (the control thread's).
  std::ostringstream gps_buf, gps_index_buf, can_rx_buf, can_tx_buf;
  std::string control_buf;
  std::unique_ptr<drivers::RecordingByteStream> gps_tap;
  std::unique_ptr<drivers::RecordingCanBus> can_tap;
  double last_cycle_t_s = 0.0, last_flush_t_s = -std::numeric_limits<double>::infinity();
  bool finished = false;
  // Shared with the camera thread and the writer thread.
  mutable std::mutex mutex;
  std::condition_variable changed;
  std::string frames_buf;
  std::uint64_t frame_count = 0;
  std::string error;
  std::deque<Batch> queue;
  bool writing = false, stopping = false;
  LogCounts written;  // what the files hold (the writer thread's)
  std::thread writer;

  static constexpr std::size_t kMaxQueued = 16;  // batches; beyond, the control thread waits for the disk

  Impl(const fs::path& d, LogManifest m, LogOptions o)
      : dir(d),
        manifest(std::move(m)),
        options(o),
        gps(d / "gps.log"),
        gps_index(d / "gps_index.csv"),
        can_rx(d / "can_rx.log"),
        can_tx(d / "can_tx.log"),
        frames(d / "frames.csv"),
        control(d / "control.csv"),
        checkpoints(d / "checkpoints.csv") {}

  bool failed() const {
    std::lock_guard lock(mutex);
    return !error.empty();
  }
  void fail(const std::string& what) {
    std::lock_guard lock(mutex);
    if (error.empty()) error = what;
  }

  static std::string take(std::ostringstream& s) {
    std::string out = std::move(s).str();
    s.str("");
    return out;
  }

  // The records since the last write-out, handed to the writer thread.
  void hand_over(double t_s) {
    Batch b;
    b.t_s = t_s;
    b.gps = take(gps_buf);
    b.gps_index = take(gps_index_buf);
    b.can_rx = take(can_rx_buf);
    b.can_tx = take(can_tx_buf);
    b.control.swap(control_buf);
    std::unique_lock lock(mutex);
    b.frames.swap(frames_buf);
    changed.wait(lock, [&] { return queue.size() < kMaxQueued || !error.empty(); });
    if (error.empty()) queue.push_back(std::move(b));
    changed.notify_all();
    last_flush_t_s = t_s;
  }

  // One batch to the files, then its checkpoint; synced when options.sync. Throws core::IoError.
  void write_out(const Batch& b) {
    gps.write(b.gps);
    gps_index.write(b.gps_index);
    can_rx.write(b.can_rx);
    can_tx.write(b.can_tx);
    frames.write(b.frames);
    control.write(b.control);
    written.gps_bytes += b.gps.size();
    written.gps_reads += count_lines(b.gps_index);
    written.can_rx += count_lines(b.can_rx);
    written.can_tx += count_lines(b.can_tx);
    written.frames += count_lines(b.frames);
    written.cycles += count_lines(b.control);
    if (options.sync) {
      for (auto* f : {&gps, &gps_index, &can_rx, &can_tx, &frames, &control}) f->sync();
      sync_dir(dir / "frames");
    }
    checkpoints.write(fmt::format("{:.6f},{},{},{},{},{},{}\n", b.t_s, written.gps_bytes, written.gps_reads, written.can_rx,
                                  written.can_tx, written.frames, written.cycles));
    if (options.sync) checkpoints.sync();
  }

  void run_writer() {
    for (;;) {
      Batch b;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return !queue.empty() || stopping; });
        if (queue.empty()) return;
        b = std::move(queue.front());
        queue.pop_front();
        writing = true;
      }
      try {
        if (!failed()) write_out(b);
      } catch (const core::IoError& e) {
        fail(e.what());
      }
      std::lock_guard lock(mutex);
      writing = false;
      changed.notify_all();
    }
  }

  // Everything handed over is on the disk; the writer thread is done.
  void stop_writer() {
    {
      std::lock_guard lock(mutex);
      stopping = true;
      changed.notify_all();
    }
    if (writer.joinable()) writer.join();
  }

  // A frame's image, written whole under its final name (a temporary file renamed).
  void write_image(const fs::path& path, const cv::Mat& image) const {
    std::vector<std::uint8_t> png;
    if (!cv::imencode(".png", image, png)) throw core::IoError(path.string(), "cannot encode the frame as PNG");
    const fs::path tmp = path.string() + ".tmp";
    AppendFile f(tmp);
    f.write(std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    if (options.sync) f.sync();
    if (::rename(tmp.c_str(), path.c_str()) != 0) throw core::IoError(path.string(), "cannot rename into place: " + errno_text());
  }
};

LogWriter::LogWriter(const fs::path& dir, LogManifest manifest, const std::string& route_text, LogOptions options) {
  if (fs::exists(dir / "manifest.json")) throw core::InputError(dir.string(), "", "already holds a log");
  std::error_code ec;
  fs::create_directories(dir / "frames", ec);
  if (ec) throw core::IoError(dir.string(), "cannot create the log folder: " + ec.message());
  // The manifest first (a reader knows the run from its first byte on), then the streams.
  core::write_text_atomically(dir / "route.rddf", route_text);
  core::write_text_atomically(dir / "manifest.json", manifest.to_json().dump(2) + "\n");
  const std::string header = gps_header(manifest.gps_baud);
  impl_ = std::make_unique<Impl>(dir, std::move(manifest), options);
  impl_->gps.write(header);
  impl_->gps_index.write(std::string(kIndexHeader) + "\n");
  impl_->frames.write(std::string(kFramesHeader) + "\n");
  impl_->control.write(std::string(kControlHeader) + "\n");
  impl_->checkpoints.write(std::string(kCheckpointHeader) + "\n");
  sync_dir(dir);
  impl_->writer = std::thread([m = impl_.get()] { m->run_writer(); });
}

LogWriter::~LogWriter() {
  if (!impl_) return;
  if (!impl_->finished && !impl_->failed()) impl_->hand_over(impl_->last_cycle_t_s);
  impl_->stop_writer();
}

void LogWriter::rectified_by(const control::CameraRig& rig, const std::string& rig_yaml) {
  auto& m = *impl_;
  {
    std::lock_guard lock(m.mutex);
    if (m.frame_count > 0 || !m.control_buf.empty() || std::isfinite(m.last_flush_t_s)) {
      throw std::logic_error("LogWriter::rectified_by: the run has begun; the rig belongs in the manifest before it");
    }
  }
  core::write_text_atomically(m.dir / kRigFile, rig_yaml);
  m.manifest.rig = rig;
  m.manifest.rig_file = kRigFile;
  core::write_text_atomically(m.dir / "manifest.json", m.manifest.to_json().dump(2) + "\n");
}

const fs::path& LogWriter::dir() const { return impl_->dir; }

void LogWriter::drain() {
  std::unique_lock lock(impl_->mutex);
  impl_->changed.wait(lock, [&] { return (impl_->queue.empty() && !impl_->writing) || !impl_->error.empty(); });
}

std::string LogWriter::error() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->error;
}

drivers::ByteStream& LogWriter::tap_gps(drivers::ByteStream& inner, const core::Clock& clock) {
  impl_->gps_tap = std::make_unique<drivers::RecordingByteStream>(inner, clock, impl_->gps_buf, impl_->gps_index_buf);
  return *impl_->gps_tap;
}

drivers::CanBus& LogWriter::tap_can(drivers::CanBus& inner, const core::Clock& clock) {
  impl_->can_tap = std::make_unique<drivers::RecordingCanBus>(inner, clock, impl_->can_rx_buf, impl_->can_tx_buf, "can0");
  return *impl_->can_tap;
}

void LogWriter::camera_frame(double t_s, const cv::Mat& left_or_raw, const cv::Mat& right) {
  auto& m = *impl_;
  if (m.failed()) return;
  const std::uint64_t n = m.frame_count++;
  const std::string left = right.empty() ? fmt::format("{:06d}.png", n) : fmt::format("{:06d}_left.png", n);
  const std::string right_name = right.empty() ? std::string() : fmt::format("{:06d}_right.png", n);
  try {
    m.write_image(m.dir / "frames" / left, left_or_raw);
    if (!right.empty()) m.write_image(m.dir / "frames" / right_name, right);
  } catch (const core::IoError& e) {
    m.fail(e.what());
    return;
  } catch (const cv::Exception& e) {
    m.fail((m.dir / "frames" / left).string() + ": cannot encode the frame: " + e.what());
    return;
  }
  std::lock_guard lock(m.mutex);
  m.frames_buf += fmt::format("{:.6f},{},{}\n", t_s, left, right_name);
}

void LogWriter::control_cycle(const control::ActuatorCommand& cmd, const std::string& mode) {
  auto& m = *impl_;
  // The command with every digit, so a replay can be compared exactly.
  m.control_buf += fmt::format("{:.6f},{:.17g},{:.17g},{:.17g},{}\n", cmd.t_s, cmd.steering_angle_rad, cmd.throttle,
                               cmd.brake, mode);
  m.last_cycle_t_s = cmd.t_s;
  if (m.failed()) {  // the log stopped: keep no buffers growing while the run goes on
    Impl::take(m.gps_buf), Impl::take(m.gps_index_buf), Impl::take(m.can_rx_buf), Impl::take(m.can_tx_buf);
    m.control_buf.clear();
    std::lock_guard lock(m.mutex);
    m.frames_buf.clear();
    return;
  }
  if (cmd.t_s - m.last_flush_t_s >= m.options.flush_period_s) m.hand_over(cmd.t_s);
}

void LogWriter::finish() {
  auto& m = *impl_;
  m.finished = true;
  if (!m.failed()) m.hand_over(m.last_cycle_t_s);
  m.stop_writer();
  if (const auto e = error(); !e.empty()) throw core::IoError(m.dir.string(), "the log stopped: " + e);
  m.manifest.end_t_s = m.last_cycle_t_s;
  m.manifest.end_counts = m.written;
  core::write_text_atomically(m.dir / "manifest.json", m.manifest.to_json().dump(2) + "\n");
}

// ---------------------------------------------------------------------------------------------
// The reader

LogCounts Log::counts() const {
  std::size_t bytes = 0;
  for (const auto& r : gps_reads) bytes += r.second;
  return {bytes, gps_reads.size(), can_rx.size(), can_tx.size(), frames.size(), cycles.size()};
}

namespace {

std::vector<drivers::CandumpRecord> parse_candump(const LineFile& f, std::size_t n) {
  std::string text;
  for (std::size_t i = 0; i < n; ++i) text += f.lines[i] + "\n";
  std::istringstream in(text);
  drivers::CandumpReader reader(in, f.path);
  std::vector<drivers::CandumpRecord> out;
  while (auto r = reader.next()) {
    r->time_s = log_time_s(r->time_s);
    r->frame.timestamp_s = r->time_s;
    out.push_back(*r);
  }
  if (!reader.errors().empty()) throw reader.errors().front();
  return out;
}

void read_gps_reads(Log& log, const LineFile& index, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t line = i + 2;
    const auto f = split_csv(index.lines[i]);
    if (f.size() != 2) throw core::InputError(index.path, std::to_string(line), "expected t_s,bytes");
    const double t = log_time_s(parse_number(f[0], index.path, line, "t_s"));
    const double b = parse_number(f[1], index.path, line, "bytes");
    if (b < 1 || b != std::floor(b) || b > 1e12) {
      throw core::InputError(index.path, std::to_string(line), "bytes must be a positive count");
    }
    log.gps_reads.emplace_back(t, std::size_t(b));
  }
}

void read_frames(Log& log, const LineFile& file, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t line = i + 2;
    const auto f = split_csv(file.lines[i]);
    if (f.size() != 3 || f[1].empty()) throw core::InputError(file.path, std::to_string(line), "expected t_s,left,right");
    if (log.manifest.camera_layout == "pair" && f[2].empty()) {
      throw core::InputError(file.path, std::to_string(line), "a two-camera log needs the right image");
    }
    for (const auto& name : {f[1], f[2]}) {
      if (name.find('/') != std::string::npos || name == "..") {
        throw core::InputError(file.path, std::to_string(line), "'" + name + "' is not a file name under frames/");
      }
    }
    log.frames.push_back({log_time_s(parse_number(f[0], file.path, line, "t_s")), f[1], f[2]});
  }
}

void read_cycles(Log& log, const LineFile& file, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t line = i + 2;
    const auto f = split_csv(file.lines[i]);
    if (f.size() != 5) throw core::InputError(file.path, std::to_string(line), "expected 5 fields");
    Log::Cycle c;
    c.command.t_s = log_time_s(parse_number(f[0], file.path, line, "t_s"));
    c.command.steering_angle_rad = parse_number(f[1], file.path, line, "steering_angle_rad");
    c.command.throttle = parse_number(f[2], file.path, line, "throttle");
    c.command.brake = parse_number(f[3], file.path, line, "brake");
    c.mode = f[4];
    log.cycles.push_back(c);
  }
}

struct Checkpoint {
  double t_s = 0.0;
  LogCounts counts;
};

}  // namespace

Log Log::read(const fs::path& dir) {
  Log log;
  log.dir = dir;
  if (!fs::is_directory(dir)) throw core::InputError(dir.string(), "", "is not a log directory");
  const fs::path mpath = dir / "manifest.json";
  if (!fs::exists(mpath)) {
    throw core::InputError(mpath.string(), "", "missing: not a log directory (a run writes its manifest before anything else)");
  }
  nlohmann::json mj;
  try {
    mj = nlohmann::json::parse(core::read_text_file(mpath, 64 << 20, "the 64 MiB a manifest may hold"));
  } catch (const nlohmann::json::parse_error& e) {
    throw core::InputError(mpath.string(), std::to_string(e.byte), "not JSON");
  }
  log.manifest = LogManifest::from_json(mj, mpath.string());
  if (const auto& rig = log.manifest.rig_file; !rig.empty() && !fs::is_regular_file(dir / rig)) {
    throw core::InputError((dir / rig).string(), "", "missing from the log (manifest.json's files.rig names it)");
  }
  const bool v1 = mj["format"] == kFormatV1;

  const auto index = read_lines(dir / "gps_index.csv", kIndexHeader);
  const auto rx = read_lines(dir / "can_rx.log", nullptr);
  const auto tx = read_lines(dir / "can_tx.log", nullptr);
  const auto frames = read_lines(dir / "frames.csv", kFramesHeader);
  const auto control = read_lines(dir / "control.csv", kControlHeader);
  // gps.log after its header (a version-1 log's through gpsd's capture reader, as it was written).
  const std::string gps_path = (dir / "gps.log").string();
  const std::string gps_file = fs::exists(dir / "gps.log") ? core::read_text_file(dir / "gps.log") : std::string();
  std::vector<std::uint8_t> gps_data;
  bool gps_header_cut = false;
  if (v1) {
    for (const auto& f : {index, frames, control}) {
      if (!f.exists) throw core::InputError(f.path, "", "missing from the log");
    }
    gps_data = drivers::parse_gpsd_capture(std::vector<std::uint8_t>(gps_file.begin(), gps_file.end()), gps_path).bytes;
  } else {
    const auto header_bytes = field<std::size_t>(mj["files"], "gps_header_bytes", mpath.string(), "files.");
    gps_header_cut = !gps_file.empty() && gps_file.size() < header_bytes;
    if (gps_file.size() > header_bytes) gps_data.assign(gps_file.begin() + std::ptrdiff_t(header_bytes), gps_file.end());
  }
  const LogCounts available{gps_data.size(), index.lines.size(), rx.lines.size(), tx.lines.size(), frames.lines.size(),
                            control.lines.size()};

  // The last checkpoint whose records are all on the disk, whole.
  Checkpoint use;
  if (v1) {
    use.counts = available;
    log.clean_end = true;
  } else {
    const auto cps = read_lines(dir / "checkpoints.csv", kCheckpointHeader);
    std::vector<Checkpoint> list;
    for (std::size_t i = 0; i < cps.lines.size(); ++i) {
      const std::size_t line = i + 2;
      const auto f = split_csv(cps.lines[i]);
      if (f.size() != 7) throw core::InputError(cps.path, std::to_string(line), fmt::format("expected {}", kCheckpointHeader));
      Checkpoint c;
      c.t_s = parse_number(f[0], cps.path, line, "t_s");
      c.counts = {parse_count(f[1], cps.path, line, "gps_bytes"), parse_count(f[2], cps.path, line, "gps_reads"),
                  parse_count(f[3], cps.path, line, "can_rx"),    parse_count(f[4], cps.path, line, "can_tx"),
                  parse_count(f[5], cps.path, line, "frames"),    parse_count(f[6], cps.path, line, "control")};
      if (!list.empty()) {  // a log only grows
        const auto& b = list.back().counts;
        if (c.t_s < list.back().t_s || c.counts.gps_bytes < b.gps_bytes || c.counts.gps_reads < b.gps_reads ||
            c.counts.can_rx < b.can_rx || c.counts.can_tx < b.can_tx || c.counts.frames < b.frames ||
            c.counts.cycles < b.cycles) {
          throw core::InputError(cps.path, std::to_string(line), "a checkpoint before the one on the line above it");
        }
      }
      list.push_back(c);
    }
    auto fits = [&](const LogCounts& c) {
      return c.gps_bytes <= available.gps_bytes && c.gps_reads <= available.gps_reads && c.can_rx <= available.can_rx &&
             c.can_tx <= available.can_tx && c.frames <= available.frames && c.cycles <= available.cycles;
    };
    std::size_t skipped = 0;
    for (auto it = list.rbegin(); it != list.rend(); ++it, ++skipped) {
      if (fits(it->counts)) {
        use = *it;
        break;
      }
    }
    const auto& m = log.manifest;
    log.clean_end = m.end_counts && *m.end_counts == use.counts && use.counts == available && index.partial_bytes == 0 &&
                    rx.partial_bytes == 0 && tx.partial_bytes == 0 && frames.partial_bytes == 0 && control.partial_bytes == 0;
    if (!log.clean_end) {
      log.cut.push_back(m.end_counts ? "the run ended cleanly, but files were cut since (a copy cut short?)"
                                     : "the run did not end cleanly (manifest.json has no end): it was killed or lost power");
      log.cut.push_back(list.empty() ? "no checkpoint: nothing was written out before it stopped"
                                     : fmt::format("read up to the checkpoint at t = {:.6f} s", use.t_s));
      if (skipped > 0) log.cut.push_back(fmt::format("{} later checkpoint(s) name records no longer whole", skipped));
      if (cps.partial_bytes > 0) log.cut.push_back(fmt::format("checkpoints.csv: {} bytes of a last line cut short left out", cps.partial_bytes));
    }
    if (gps_header_cut) {
      log.cut.push_back("gps.log: its header cut short");
    } else if (available.gps_bytes > use.counts.gps_bytes) {
      log.cut.push_back(fmt::format("gps.log: {} bytes after the checkpoint left out", available.gps_bytes - use.counts.gps_bytes));
    }
    for (const auto& [f, n, what] : {std::tuple{&index, use.counts.gps_reads, "reads"},
                                     std::tuple{&rx, use.counts.can_rx, "frames"},
                                     std::tuple{&tx, use.counts.can_tx, "frames"},
                                     std::tuple{&frames, use.counts.frames, "frames"},
                                     std::tuple{&control, use.counts.cycles, "cycles"}}) {
      if (auto note = cut_note(*f, std::size_t(n), what); !note.empty()) log.cut.push_back(note);
    }
  }
  log.complete_to_s = use.t_s;

  log.gps_bytes.assign(gps_data.begin(), gps_data.begin() + std::ptrdiff_t(use.counts.gps_bytes));
  read_gps_reads(log, index, std::size_t(use.counts.gps_reads));
  std::size_t total = 0;
  for (const auto& r : log.gps_reads) total += r.second;
  if (total != log.gps_bytes.size()) {
    throw core::InputError(index.path, "", fmt::format("the reads add up to {} bytes, gps.log holds {}", total, log.gps_bytes.size()));
  }
  log.can_rx = parse_candump(rx, std::size_t(use.counts.can_rx));
  log.can_tx = parse_candump(tx, std::size_t(use.counts.can_tx));
  read_frames(log, frames, std::size_t(use.counts.frames));
  read_cycles(log, control, std::size_t(use.counts.cycles));
  if (v1 || log.clean_end) log.complete_to_s = log.cycles.empty() ? 0.0 : log.cycles.back().command.t_s;
  return log;
}

navigation::Route log_route(const Log& log, int max_waypoints) {
  const auto route = navigation::load_rddf((log.dir / "route.rddf").string(), max_waypoints);
  const auto& m = log.manifest;
  if (!m.route_from_station_m || !m.route_distance_m) return route;
  return navigation::route_section(navigation::Corridor(route), *m.route_from_station_m, *m.route_distance_m);
}

}  // namespace sleipnir::record
