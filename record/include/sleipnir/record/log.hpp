#pragma once
// A run's log directory, written live (`sleipnir sim --record DIR`, `sleipnir drive --record DIR`)
// and replayed on a bench (`sleipnir replay DIR`, record/replay.hpp):
//
//   manifest.json   clock, seed, configuration text, the camera rig, versions, the files below
//   route.rddf      the route driven
//   gps.log         GPS bytes as the driver read them (gpsd capture format: "#" header, raw bytes)
//   gps_index.csv   t_s,bytes per read (how the bytes were split in time)
//   can_rx.log      frames the stack received (candump -l), receive timestamps
//   can_tx.log      frames the stack sent (candump -l): its commands
//   frames.csv      t_s,file[,file] per camera frame; frames/NNNNNN.png (the mirror box's raw
//                   sensor frame) or NNNNNN_left.png and NNNNNN_right.png (a two-camera pair)
//   control.csv     t_s,steering_angle_rad,throttle,brake,mode per control cycle
//
// Times have microsecond resolution. The simulator's clock ticks whole microseconds, so a replay
// sees the very same times, bytes, frames and images, and must send the very same frames.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/drivers/candump.hpp"
#include "sleipnir/drivers/recording.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"

namespace sleipnir::record {

/// A time as a log keeps it: whole microseconds (the simulator's clock ticks them, so a replay
/// sees the very times the run saw).
inline double log_time_s(double t_s) { return double(std::llround(t_s * 1e6)) / 1e6; }

struct LogManifest {
  std::string clock = "simulation";     // "simulation" (lock-step) or "system" (a vehicle or bench)
  std::uint32_t seed = 0;
  std::string config_yaml;              // the configuration file's text in effect ("" = the defaults in code)
  nlohmann::json overrides = nlohmann::json::object();  // command-line overrides of it (e.g. "perception")
  control::CameraRig rig;               // the stereo rig as perception sees it
  std::string camera_layout = "mirror_box";  // "mirror_box" or "pair"
  nlohmann::json versions = nlohmann::json::object();

  nlohmann::json to_json() const;
  /// Throws core::InputError naming `source` for a missing or mistyped field.
  static LogManifest from_json(const nlohmann::json& j, const std::string& source);
  /// A run's manifest: its clock ("simulation" or "system"), the configuration text in effect,
  /// the rig perception saw and how the frames are laid out; the build's versions.
  static LogManifest for_run(std::string clock, std::string config_yaml, const control::CameraRig& rig,
                             std::string camera_layout);
};

/// The versions of sleipnir and the libraries it was built with, for the manifest.
nlohmann::json build_versions();

/// Writes a log directory while the stack runs. The taps wrap the stack's links before the stack
/// is built on them; finish() writes the manifest (a log without one is incomplete).
class LogWriter {
 public:
  /// Creates `dir` (which must not hold a log already) and writes the route driven (RDDF text).
  LogWriter(const std::filesystem::path& dir, const std::string& route_rddf, int gps_baud);
  ~LogWriter();

  drivers::ByteStream& tap_gps(drivers::ByteStream& inner, const core::Clock& clock);
  drivers::CanBus& tap_can(drivers::CanBus& inner, const core::Clock& clock);
  /// A camera frame as the camera delivered it: the mirror box's raw frame (right empty) or a pair.
  /// It may be called from another thread than the taps and control_cycle (a camera thread), but
  /// from one thread only.
  void camera_frame(double t_s, const cv::Mat& left_or_raw, const cv::Mat& right = {});
  void control_cycle(const control::ActuatorCommand& cmd, const std::string& mode);
  void finish(const LogManifest& manifest);
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::ofstream gps_, gps_index_, can_rx_, can_tx_, frames_, control_;
  std::unique_ptr<drivers::RecordingByteStream> gps_tap_;
  std::unique_ptr<drivers::RecordingCanBus> can_tap_;
  std::uint64_t frame_count_ = 0;
};

/// A log directory read back (images are loaded as the replay reaches them).
struct Log {
  std::filesystem::path dir;
  LogManifest manifest;
  std::vector<std::uint8_t> gps_bytes;
  std::vector<std::pair<double, std::size_t>> gps_reads;  // (t_s, bytes) in order
  std::vector<drivers::CandumpRecord> can_rx, can_tx;
  struct Frame {
    double t_s = 0.0;
    std::string left, right;  // file names under dir/frames; right empty for a raw mirror-box frame
  };
  std::vector<Frame> frames;
  struct Cycle {
    control::ActuatorCommand command;
    std::string mode;
  };
  std::vector<Cycle> cycles;

  /// Throws core::InputError naming the file and line for anything malformed or missing.
  static Log read(const std::filesystem::path& dir);
};

}  // namespace sleipnir::record
