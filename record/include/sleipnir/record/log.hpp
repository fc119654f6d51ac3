#pragma once
// A run's log directory, written live (`sleipnir sim --record DIR`, `sleipnir drive --record DIR`)
// and replayed on a bench (`sleipnir replay DIR`, record/replay.hpp; `sleipnir log check DIR`):
//
//   manifest.json    written first, atomically: clock, seed, configuration text, the camera rig,
//                    versions, the route section, the files below; at a clean end rewritten with
//                    its `end` (the time and the counts of every stream)
//   route.rddf       the route file as it was read, byte for byte (a section of it: manifest `route`)
//   rig.yaml         only when the stack rectified the raw mirror-box frames through a calibrated
//                    rig (a trial with sim.site_visit.raw_frame): that rig file (manifest
//                    `files.rig`), so a replay rectifies them by the very same remap
//   gps.log          GPS bytes as the driver read them (gpsd capture format: "#" header, raw bytes)
//   gps_index.csv    t_s,bytes per read (how the bytes were split in time)
//   can_rx.log       frames the stack received (candump -l), receive timestamps
//   can_tx.log       frames the stack sent (candump -l): its commands
//   frames.csv       t_s,left,right per camera frame; frames/NNNNNN.png (the mirror box's raw
//                    sensor frame) or NNNNNN_left.png and NNNNNN_right.png (a two-camera pair),
//                    each written whole (a temporary name, then renamed) before its line
//   control.csv      t_s,steering_angle_rad,throttle,brake,mode per control cycle
//   checkpoints.csv  t_s and the count of every stream (bytes of gps.log, lines of the others)
//                    each time the streams were written out together
//
// Crash-safe: every stream is kept in whole records and written out, all together, at the end of
// a control cycle at least every `record.flush_period_s` of the log's clock (synced to the disk
// with `record.sync`), then a checkpoint line is appended. A log cut anywhere (SIGKILL, a power
// cut, a full disk, a file truncated at any byte) is read up to its last checkpoint whose records
// are all whole: a consistent cut at a cycle's end, which replays exactly as far as it goes; what
// lies beyond is named in Log::cut. At most one flush period of data is at risk.
//
// Times have microsecond resolution. The simulator's clock ticks whole microseconds, so a replay
// sees the very same times, bytes, frames and images, and must send the very same frames.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/byte_stream.hpp"
#include "sleipnir/drivers/can_bus.hpp"
#include "sleipnir/drivers/candump.hpp"
#include "sleipnir/navigation/rddf.hpp"

namespace sleipnir::record {

/// A time as a log keeps it: whole microseconds (the simulator's clock ticks them, so a replay
/// sees the very times the run saw).
inline double log_time_s(double t_s) { return double(std::llround(t_s * 1e6)) / 1e6; }

struct LogOptions {
  double flush_period_s = 0.5;  // of the log's clock: the most data a crash may take
  bool sync = true;             // each flush reaches the disk (fdatasync), so a power cut takes no more

  static const core::ParamTable<LogOptions>& params() {
    using O = LogOptions;
    static const auto t = core::ParamTable<O>()
                              .add(SLEIPNIR_PARAM(flush_period_s), "s", 0.0, 1.0,
                                   "a log's streams are written out together at least this often (at a cycle's end); "
                                   "a crash loses at most this much of the log")
                              .add(SLEIPNIR_PARAM(sync),
                                   "each write-out of a log is synced to the disk (survives a power cut, not only a crash)");
    return t;
  }
};

/// How far each stream of a log goes: at a checkpoint, at the clean end, or as read.
struct LogCounts {
  std::uint64_t gps_bytes = 0, gps_reads = 0, can_rx = 0, can_tx = 0, frames = 0, cycles = 0;
  bool operator==(const LogCounts&) const = default;
};

struct LogManifest {
  std::string clock = "simulation";     // "simulation" (lock-step) or "system" (a vehicle or bench)
  std::uint32_t seed = 0;
  std::string config_yaml;              // the configuration file's text in effect ("" = the defaults in code)
  nlohmann::json overrides = nlohmann::json::object();  // command-line overrides of it (e.g. "perception")
  control::CameraRig rig;               // the stereo rig as perception sees it
  // The rig file in the log folder that the raw frames were rectified through ("" = none: the
  // ideal split of the mirror box, or pairs logged already rectified). Optional in the JSON.
  std::string rig_file;
  std::string camera_layout = "mirror_box";  // "mirror_box" or "pair"
  nlohmann::json versions = nlohmann::json::object();
  std::string route_source;             // the route file's path when it was read (for people)
  // The section of route.rddf driven (navigation::route_section), exactly as the run computed it.
  std::optional<double> route_from_station_m, route_distance_m;
  int gps_baud = 57600;                 // in gps.log's header
  // Written at a clean end (LogWriter::finish): the last cycle's time and every stream's count.
  std::optional<double> end_t_s;
  std::optional<LogCounts> end_counts;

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

/// Writes a log directory while the stack runs. The constructor writes the manifest (everything
/// but its end) before any stream; the taps wrap the stack's links before the stack is built on
/// them; control_cycle() ends each cycle and hands the streams to the writer thread on the flush
/// period; finish() writes them out a last time and adds the manifest's end.
///
/// The record calls never throw: a write that fails (a full disk) stops the log, the run goes
/// on, and finish() throws core::IoError naming the file.
class LogWriter {
 public:
  /// Creates `dir` (which must not hold a log already; core::InputError) and writes `route_text`
  /// (the route file's bytes) and the manifest. A folder or file that cannot be written is a
  /// core::IoError.
  LogWriter(const std::filesystem::path& dir, LogManifest manifest, const std::string& route_text,
            LogOptions options = {});
  /// Writes out what is buffered (with a checkpoint) if finish() was not called: a run that
  /// ended by an exception keeps its log up to its last cycle, without the manifest's end.
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  drivers::ByteStream& tap_gps(drivers::ByteStream& inner, const core::Clock& clock);
  drivers::CanBus& tap_can(drivers::CanBus& inner, const core::Clock& clock);
  /// A camera frame as the camera delivered it: the mirror box's raw frame (right empty) or a pair.
  /// It may be called from another thread than the taps and control_cycle (a camera thread), but
  /// from one thread only.
  void camera_frame(double t_s, const cv::Mat& left_or_raw, const cv::Mat& right = {});
  /// Ends a control cycle: its command; the streams are written out when the flush period is up.
  void control_cycle(const control::ActuatorCommand& cmd, const std::string& mode);
  /// Writes everything out and adds the manifest's end. Throws core::IoError for a write that
  /// failed during the run or now.
  void finish();
  /// The stack rectifies the raw frames through a calibrated rig to `rig`: writes `rig_yaml` (its
  /// rig file, perception::MirrorBox::to_yaml) as rig.yaml and rewrites the manifest with `rig`,
  /// naming the file. Before the run's first frame or cycle (std::logic_error after); a write
  /// that fails is a core::IoError, as in the constructor.
  void rectified_by(const control::CameraRig& rig, const std::string& rig_yaml);
  const std::filesystem::path& dir() const;
  /// Waits until every write-out so far is on the disk (a writer thread does them, so that a slow
  /// disk never holds up a control cycle; more than 16 waiting make control_cycle wait too).
  void drain();
  /// The first write that failed ("" while none has).
  std::string error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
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

  // How the run ended: with the manifest's end and every stream whole (clean), or cut (killed, a
  // power cut, a truncated copy). A cut log is read up to `complete_to_s`, its last checkpoint
  // whose records are all whole; `cut` names what lies beyond it, one line per file.
  bool clean_end = false;
  double complete_to_s = 0.0;
  std::vector<std::string> cut;

  LogCounts counts() const;

  /// Throws core::InputError naming the file and line for anything malformed, a rig file the
  /// manifest names that is not there, or a directory that holds no manifest.json (not a log). A log cut at any byte is read, not refused.
  static Log read(const std::filesystem::path& dir);
};

/// The route the log's run drove: route.rddf, and the section of it the manifest names.
navigation::Route log_route(const Log& log, int max_waypoints = navigation::kDefaultMaxRouteWaypoints);

}  // namespace sleipnir::record
