// `sleipnir gps decode FILE` and `sleipnir gps listen --device ... --baud ...`: one JSON line per
// epoch in gpsd's TPV vocabulary, then one SUMMARY line.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include <GeographicLib/LocalCartesian.hpp>

#include "commands.hpp"
#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/gps_receiver.hpp"
#include "sleipnir/drivers/gpsd_capture.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/report/track_plot.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_interrupt(int) { g_stop = true; }

void print_problems(const drivers::GpsDecodeSummary& s, const std::string& source) {
  for (const auto& p : s.problems) std::cerr << source << ":byte " << p.offset << ": " << p.reason << "\n";
  if (s.problems_unlisted > 0) {
    std::cerr << source << ": " << s.problems_unlisted << " more problems not listed (the first " << s.problems.size()
              << " are)\n";
  }
}

/// The decoded track on a local ENU plane around its first fix (report::plot_track): 3D fixes
/// green, 2D orange, a line between consecutive fixes less than 5 s apart, metre axes, north up.
void write_track_png(const std::vector<drivers::GpsFix>& fixes, const std::string& title, const std::string& path) {
  std::vector<report::TrackPoint> track;
  std::optional<GeographicLib::LocalCartesian> local;
  const drivers::GpsFix* previous = nullptr;
  for (const auto& f : fixes) {
    if (!f.has_position()) continue;
    if (!local) local.emplace(*f.latitude_deg, *f.longitude_deg, 0.0);
    report::TrackPoint p;
    double up = 0.0;
    local->Forward(*f.latitude_deg, *f.longitude_deg, 0.0, p.east_m, p.north_m, up);
    p.colour = f.mode == drivers::FixMode::k3D ? cv::Scalar(40, 160, 40) : cv::Scalar(0, 140, 255);
    p.joined = previous && previous->time_of_day_s && f.time_of_day_s && std::abs(*f.time_of_day_s - *previous->time_of_day_s) < 5.0;
    track.push_back(p);
    previous = &f;
  }
  if (track.empty()) throw core::InputError(path, "", "no fix with a position to draw");
  report::TrackPlotOptions o;
  o.max_size_px = 640;
  o.title = title;
  o.subtitle = std::to_string(track.size()) + " fixes: green 3D, orange 2D; grey: consecutive fixes";
  report::write_png(path, report::plot_track(nullptr, track, o));
}

struct GpsCommandArgs {
  std::string file;
  std::string config;
  std::string protocol;
  std::string device;
  int baud = 0;
  double duration_s = 0.0;
  bool problems = false;
  bool no_configure = false;
  std::string png;
};

/// Defaults, then the config file's sections, then what the command line says.
void load_options(const GpsCommandArgs& a, drivers::GpsDecoderOptions& dec, drivers::SerialPortOptions* serial) {
  if (!a.config.empty()) {
    const auto cfg = vehicle::vehicle_config(core::ConfigFile::load(a.config));
    dec = cfg.gps.decoder;
    if (serial) *serial = cfg.gps.serial;
  }
  if (!a.protocol.empty()) dec.protocol = a.protocol;
  if (serial && !a.device.empty()) serial->device = a.device;
  if (serial && a.baud != 0) serial->baud = a.baud;
}
}  // namespace

void register_gps(CLI::App& app) {
  auto* gps = app.add_subcommand("gps", "GPS receiver tools (NMEA 0183, Navcom NCT): decode a capture, listen to a port");
  gps->require_subcommand(1);
  static GpsCommandArgs args;
  const auto protocols = CLI::IsMember({"auto", "nmea", "navcom"});

  auto* decode = gps->add_subcommand("decode", "Decode a capture (gpsd .log or raw receiver bytes) to TPV JSON lines");
  decode->add_option("FILE", args.file, "capture file")->required();
  decode->add_option("--protocol", args.protocol, "auto (default), nmea or navcom")->check(protocols);
  decode->add_option("--config", args.config, "configuration file (config/sleipnir.yaml or a part of it): gps.decoder");
  decode->add_flag("--problems", args.problems, "list refused sentences/frames on stderr (source:byte N: reason)");
  decode->add_option("--png", args.png, "also draw the decoded track (ENU metres around the first fix) into this PNG");
  decode->callback([] {
    drivers::GpsDecoderOptions options;
    load_options(args, options, nullptr);
    const auto capture = drivers::read_gpsd_capture(args.file);
    drivers::GpsDecoder decoder(options);
    if (capture.date) {  // gpsd's "Date:" header: the date for epochs before the first RMC/ZDA
      decoder.nmea().set_assumed_date(std::stoi(capture.date->substr(0, 4)), std::stoi(capture.date->substr(5, 2)),
                                      std::stoi(capture.date->substr(8, 2)));
    }
    std::vector<drivers::GpsFix> fixes;
    decoder.push(capture.bytes, fixes);
    decoder.flush(fixes);
    for (const auto& f : fixes) std::cout << drivers::tpv_json(f) << "\n";
    const auto summary = decoder.summary();
    std::cout << drivers::summary_json(summary) << std::endl;
    if (args.problems) print_problems(summary, args.file);
    if (!args.png.empty() && summary.units > 0) {
      write_track_png(fixes, std::filesystem::path(args.file).filename().string() + " (" + protocol_name(summary.protocol) + ")",
                      args.png);
    }
    if (summary.units == 0) {
      throw core::InputError(args.file, "", "no NMEA sentence or NCT frame found in " + std::to_string(capture.bytes.size()) +
                                                " bytes after the header");
    }
  });

  auto* listen = gps->add_subcommand("listen", "Read a receiver on a serial port and print TPV JSON lines live");
  listen->add_option("--device", args.device, "serial device (default from --config, else /dev/ttyUSB0)");
  listen->add_option("--baud", args.baud, "4800, 9600, 19200, 38400, 57600 or 115200 (default 57600)");
  listen->add_option("--protocol", args.protocol, "auto (default), nmea or navcom")->check(protocols);
  listen->add_option("--config", args.config, "YAML file with gps.decoder and gps.serial settings");
  listen->add_option("--duration", args.duration_s, "stop after this many seconds (default: until Ctrl-C)")->check(number_in(0.0));
  listen->add_flag("--no-configure", args.no_configure, "do not send the Navcom data requests at start-up");
  listen->add_flag("--problems", args.problems, "list refused sentences/frames on stderr at the end");
  listen->callback([] {
    drivers::GpsDecoderOptions options;
    drivers::SerialPortOptions serial;
    load_options(args, options, &serial);
    drivers::SerialPortStream port(serial);
    // The port is open: what the receiver sends from now on is read (a test starts its device then).
    std::cerr << "gps listen: " << serial.device << " at " << serial.baud << " baud" << std::endl;
    const core::SteadyClock clock;
    // Configures a Navcom (PVT, channel status, identification) once it is recognised.
    drivers::GpsReceiver receiver(port, clock, options, !args.no_configure);
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    std::vector<drivers::ReceivedFix> fixes;
    drivers::StreamStatus status = drivers::StreamStatus::kOk;
    while (!g_stop && (args.duration_s <= 0.0 || clock.now_s() < args.duration_s)) {
      status = receiver.poll(0.2, fixes);
      for (const auto& f : fixes) std::cout << drivers::tpv_json(f.fix) << std::endl;
      fixes.clear();
      if (status == drivers::StreamStatus::kError) {
        std::cerr << serial.device << ": read failed: " << port.last_error() << "\n";
        exit_code = 1;
        break;
      }
      if (status == drivers::StreamStatus::kEnd) break;
    }
    if (status != drivers::StreamStatus::kEnd) receiver.flush(fixes);
    for (const auto& f : fixes) std::cout << drivers::tpv_json(f.fix) << "\n";
    const auto summary = receiver.summary();
    std::cout << drivers::summary_json(summary) << std::endl;
    if (args.problems) print_problems(summary, serial.device);
  });
}

}  // namespace sleipnir::apps
