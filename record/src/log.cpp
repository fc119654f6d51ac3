#include "sleipnir/record/log.hpp"

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Core>
#include <fmt/format.h>
#include <opencv2/core/version.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/build_info.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/gpsd_capture.hpp"

namespace sleipnir::record {

namespace fs = std::filesystem;

namespace {

std::ofstream open_out(const fs::path& p, bool binary = false) {
  std::ofstream f(p, binary ? std::ios::binary : std::ios::out);
  if (!f) throw core::InputError(p.string(), "", "cannot create the log file");
  return f;
}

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

// The CSV file's lines after its header, with their line numbers.
std::vector<std::pair<std::size_t, std::string>> csv_rows(const fs::path& p, const std::string& header) {
  std::ifstream f(p);
  if (!f) throw core::InputError(p.string(), "", "missing from the log");
  std::string line;
  if (!std::getline(f, line) || line != header) {
    throw core::InputError(p.string(), "1", "expected the header '" + header + "'");
  }
  std::vector<std::pair<std::size_t, std::string>> rows;
  for (std::size_t n = 2; std::getline(f, line); ++n)
    if (!line.empty()) rows.emplace_back(n, line);
  return rows;
}

std::vector<drivers::CandumpRecord> read_candump(const fs::path& p) {
  std::ifstream f(p);
  if (!f) throw core::InputError(p.string(), "", "missing from the log");
  drivers::CandumpReader reader(f, p.string());
  std::vector<drivers::CandumpRecord> out;
  while (auto r = reader.next()) {
    r->time_s = log_time_s(r->time_s);
    r->frame.timestamp_s = r->time_s;
    out.push_back(*r);
  }
  if (!reader.errors().empty()) throw reader.errors().front();
  return out;
}

nlohmann::json rig_json(const control::CameraRig& r) {
  const auto& g = r.geometry;
  const auto& m = r.mount;
  return {{"width_px", g.width_px}, {"height_px", g.height_px}, {"fx_px", g.fx_px}, {"fy_px", g.fy_px},
          {"cx_px", g.cx_px}, {"cy_px", g.cy_px}, {"baseline_m", g.baseline_m}, {"transposed", r.transposed},
          {"mount", {{"x_m", m.x_m}, {"y_m", m.y_m}, {"height_m", m.height_m}, {"pitch_rad", m.pitch_rad},
                     {"yaw_rad", m.yaw_rad}, {"roll_rad", m.roll_rad}}}};
}

template <typename T>
T field(const nlohmann::json& j, const char* key, const std::string& source, const std::string& where) {
  if (!j.contains(key)) throw core::InputError(source, where + key, "missing");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw core::InputError(source, where + key, "has the wrong type");
  }
}

}  // namespace

nlohmann::json LogManifest::to_json() const {
  return {{"format", "sleipnir-log/1"},
          {"clock", clock},
          {"seed", seed},
          {"config_yaml", config_yaml},
          {"overrides", overrides},
          {"camera_layout", camera_layout},
          {"rig", rig_json(rig)},
          {"versions", versions},
          {"files",
           {{"route", "route.rddf"}, {"gps", "gps.log"}, {"gps_index", "gps_index.csv"}, {"can_rx", "can_rx.log"},
            {"can_tx", "can_tx.log"}, {"frames", "frames.csv"}, {"control", "control.csv"}}}};
}

LogManifest LogManifest::from_json(const nlohmann::json& j, const std::string& source) {
  if (field<std::string>(j, "format", source, "") != "sleipnir-log/1") {
    throw core::InputError(source, "format", "not a sleipnir log (expected \"sleipnir-log/1\")");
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

LogWriter::LogWriter(const fs::path& dir, const std::string& route_rddf, int gps_baud) : dir_(dir) {
  if (fs::exists(dir_ / "manifest.json")) throw core::InputError(dir_.string(), "", "already holds a log");
  fs::create_directories(dir_ / "frames");
  open_out(dir_ / "route.rddf") << route_rddf;
  gps_ = open_out(dir_ / "gps.log", true);
  drivers::write_gpsd_capture_header(gps_, "sleipnir GPS recording", gps_baud);
  gps_index_ = open_out(dir_ / "gps_index.csv");
  can_rx_ = open_out(dir_ / "can_rx.log");
  can_tx_ = open_out(dir_ / "can_tx.log");
  frames_ = open_out(dir_ / "frames.csv");
  frames_ << "t_s,left,right\n";
  control_ = open_out(dir_ / "control.csv");
  control_ << "t_s,steering_angle_rad,throttle,brake,mode\n";
}

LogWriter::~LogWriter() = default;

drivers::ByteStream& LogWriter::tap_gps(drivers::ByteStream& inner, const core::Clock& clock) {
  gps_tap_ = std::make_unique<drivers::RecordingByteStream>(inner, clock, gps_, gps_index_);
  return *gps_tap_;
}

drivers::CanBus& LogWriter::tap_can(drivers::CanBus& inner, const core::Clock& clock) {
  can_tap_ = std::make_unique<drivers::RecordingCanBus>(inner, clock, can_rx_, can_tx_, "can0");
  return *can_tap_;
}

void LogWriter::camera_frame(double t_s, const cv::Mat& left_or_raw, const cv::Mat& right) {
  const std::uint64_t n = frame_count_++;
  const std::string left = right.empty() ? fmt::format("{:06d}.png", n) : fmt::format("{:06d}_left.png", n);
  const std::string right_name = right.empty() ? std::string() : fmt::format("{:06d}_right.png", n);
  if (!cv::imwrite((dir_ / "frames" / left).string(), left_or_raw) ||
      (!right.empty() && !cv::imwrite((dir_ / "frames" / right_name).string(), right))) {
    throw core::InputError((dir_ / "frames" / left).string(), "", "cannot write the frame");
  }
  frames_ << fmt::format("{:.6f},{},{}\n", t_s, left, right_name);
}

void LogWriter::control_cycle(const control::ActuatorCommand& cmd, const std::string& mode) {
  // The command with every digit, so a replay can be compared exactly.
  control_ << fmt::format("{:.6f},{:.17g},{:.17g},{:.17g},{}\n", cmd.t_s, cmd.steering_angle_rad, cmd.throttle,
                          cmd.brake, mode);
}

void LogWriter::finish(const LogManifest& manifest) {
  for (auto* f : {&gps_, &gps_index_, &can_rx_, &can_tx_, &frames_, &control_}) f->flush();
  auto out = open_out(dir_ / "manifest.json");
  out << manifest.to_json().dump(2) << "\n";
}

Log Log::read(const fs::path& dir) {
  Log log;
  log.dir = dir;
  const fs::path mpath = dir / "manifest.json";
  std::ifstream mf(mpath);
  if (!mf) throw core::InputError(mpath.string(), "", "missing: not a log directory, or the run did not finish");
  nlohmann::json mj;
  try {
    mj = nlohmann::json::parse(mf);
  } catch (const nlohmann::json::parse_error& e) {
    throw core::InputError(mpath.string(), std::to_string(e.byte), "not JSON");
  }
  log.manifest = LogManifest::from_json(mj, mpath.string());

  const auto capture = drivers::read_gpsd_capture((dir / "gps.log").string());
  log.gps_bytes = capture.bytes;
  std::size_t total = 0;
  const std::string index = (dir / "gps_index.csv").string();
  for (const auto& [n, line] : csv_rows(dir / "gps_index.csv", "t_s,bytes")) {
    const auto f = split_csv(line);
    if (f.size() != 2) throw core::InputError(index, std::to_string(n), "expected t_s,bytes");
    const double t = log_time_s(parse_number(f[0], index, n, "t_s"));
    const double b = parse_number(f[1], index, n, "bytes");
    if (b < 1 || b != std::floor(b)) throw core::InputError(index, std::to_string(n), "bytes must be a positive count");
    log.gps_reads.emplace_back(t, std::size_t(b));
    total += std::size_t(b);
  }
  if (total != log.gps_bytes.size()) {
    throw core::InputError(index, "", fmt::format("the reads add up to {} bytes, gps.log holds {}", total, log.gps_bytes.size()));
  }
  log.can_rx = read_candump(dir / "can_rx.log");
  log.can_tx = read_candump(dir / "can_tx.log");

  const std::string frames = (dir / "frames.csv").string();
  for (const auto& [n, line] : csv_rows(dir / "frames.csv", "t_s,left,right")) {
    const auto f = split_csv(line);
    if (f.size() != 3 || f[1].empty()) throw core::InputError(frames, std::to_string(n), "expected t_s,left,right");
    if (log.manifest.camera_layout == "pair" && f[2].empty()) {
      throw core::InputError(frames, std::to_string(n), "a two-camera log needs the right image");
    }
    log.frames.push_back({log_time_s(parse_number(f[0], frames, n, "t_s")), f[1], f[2]});
  }
  const std::string control = (dir / "control.csv").string();
  for (const auto& [n, line] : csv_rows(dir / "control.csv", "t_s,steering_angle_rad,throttle,brake,mode")) {
    const auto f = split_csv(line);
    if (f.size() != 5) throw core::InputError(control, std::to_string(n), "expected 5 fields");
    Cycle c;
    c.command.t_s = log_time_s(parse_number(f[0], control, n, "t_s"));
    c.command.steering_angle_rad = parse_number(f[1], control, n, "steering_angle_rad");
    c.command.throttle = parse_number(f[2], control, n, "throttle");
    c.command.brake = parse_number(f[3], control, n, "brake");
    c.mode = f[4];
    log.cycles.push_back(c);
  }
  return log;
}

}  // namespace sleipnir::record
