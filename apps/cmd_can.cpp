// `sleipnir can record|decode|play`: the CAN bus tools.
//   record --bus BUS -o FILE   frames from a bus into a candump log
//   decode FILE                every frame of a candump log through the DBC, as JSON lines
//   play FILE --bus BUS        a candump log back onto a bus with its original timing

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/can_bus.hpp"
#include "sleipnir/drivers/can_options.hpp"
#include "sleipnir/drivers/candump.hpp"
#include "sleipnir/drivers/dbc.hpp"

namespace sleipnir::apps {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::string hex_id(const drivers::CanFrame& f) {
  char b[16];
  std::snprintf(b, sizeof b, f.extended ? "0x%08X" : "0x%03X", unsigned(f.id));
  return b;
}

std::string hex_data(const drivers::CanFrame& f) {
  std::string s;
  char b[3];
  for (int i = 0; i < f.dlc && !f.remote; ++i) {
    std::snprintf(b, sizeof b, "%02X", f.data[std::size_t(i)]);
    s += b;
  }
  return s;
}

/// A value as JSON: whole numbers as integers, others rounded to the signal's resolution.
nlohmann::ordered_json value_json(const drivers::DbcSignal& s, double v) {
  if (std::isnan(v)) return nullptr;
  if (s.factor == std::floor(s.factor) && s.offset == std::floor(s.offset)) return static_cast<long long>(std::llround(v));
  return v;
}

int record(const std::string& bus_spec, const std::string& out_path, const std::string& iface, double duration_s,
           long count) {
  core::SteadyClock clock;
  const double epoch_at_start =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - clock.now_s();
  // An slcan adapter's bus errors are logged as error frames, as candump logs SocketCAN's.
  auto bus = drivers::open_can_bus(bus_spec, clock, drivers::CanOptions{}.slcan_status_period_s);
  std::ofstream out(out_path);
  if (!out) throw core::IoError(out_path, "cannot create the log");
  drivers::CandumpWriter writer(out);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  long n = 0;
  drivers::CanFrame f;
  while (!g_stop && (count <= 0 || n < count) && (duration_s <= 0 || clock.now_s() < duration_s)) {
    const auto st = bus->receive(f, 0.1);
    if (st == drivers::CanStatus::kTimeout) continue;
    if (st != drivers::CanStatus::kOk) {
      std::cerr << "sleipnir can record: " << bus->name() << ": " << drivers::to_string(st) << "\n";
      return 1;
    }
    writer.write(f, iface, epoch_at_start + f.timestamp_s);
    out.flush();
    if (!out) throw core::IoError(out_path, "cannot write (the disk full?) after " + std::to_string(n) + " frames");
    ++n;
  }
  const auto h = bus->health();
  std::cerr << "recorded " << n << " frames from " << bus->name() << " to " << out_path << " (" << h.error_frames
            << " error frames, " << h.rx_dropped << " dropped)\n";
  return 0;
}

int decode(const std::string& path, const std::string& dbc_path) {
  const auto dbc = drivers::Dbc::load(core::resolve_project_file(dbc_path).string());
  std::optional<drivers::AtvProtocol> atv;
  try {
    atv.emplace(dbc);
  } catch (const core::InputError&) {
    // not the ATV database: decode signals, skip the counter/checksum check
  }
  core::require_input_file(path);
  std::ifstream in(path);
  if (!in) throw core::InputError(path, "", "cannot open the log");
  drivers::CandumpReader reader(in, path);
  std::map<std::string, long> unknown;
  long decoded = 0, remote = 0;
  std::vector<double> values;
  while (auto r = reader.next()) {
    const auto& f = r->frame;
    nlohmann::ordered_json j{{"time_s", r->time_s}, {"interface", r->interface}, {"id", hex_id(f)}};
    if (f.error) {
      j["error_frame"] = true;
      j["error_class"] = f.id;
      std::cout << j.dump() << "\n";
      continue;
    }
    if (f.remote) {  // a request for the message, carrying no data: nothing to decode
      j["remote"] = true;
      j["dlc"] = f.dlc;
      if (const auto* m = dbc.find(f.id, f.extended)) j["message"] = m->name;
      std::cout << j.dump() << "\n";
      ++remote;
      continue;
    }
    const auto st = dbc.decode(f, values);
    if (!st) {
      j["data"] = hex_data(f);
      if (st.code == drivers::DbcCode::kUnknownMessage) {
        j["unknown"] = true;
        ++unknown[hex_id(f)];
      } else {
        j["message"] = st.message->name;
        j["error"] = st.message_text();
      }
      std::cout << j.dump() << "\n";
      continue;
    }
    j["message"] = st.message->name;
    nlohmann::ordered_json signals = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto& s = st.message->signals[i];
      nlohmann::ordered_json sj{{"value", value_json(s, values[i])}, {"unit", s.unit}};
      if (!s.value_names.empty() && !std::isnan(values[i])) {
        const auto it = s.value_names.find(std::llround((values[i] - s.offset) / s.factor));
        if (it != s.value_names.end()) sj["label"] = it->second;
      }
      signals[s.name] = sj;
    }
    j["signals"] = signals;
    if (atv) {
      const auto d = atv->decode(f);
      if (d.status != drivers::AtvStatus::kUnknownMessage) j["integrity"] = drivers::to_string(d.status);
    }
    std::cout << j.dump() << "\n";
    ++decoded;
  }
  for (const auto& e : reader.errors()) std::cerr << "sleipnir: " << e.what() << "\n";
  std::cerr << "decoded " << decoded << " frames";
  if (remote > 0) std::cerr << "; " << remote << " remote requests";
  if (!unknown.empty()) {
    std::cerr << "; ids not in " << dbc_path << ":";
    for (const auto& [id, n] : unknown) std::cerr << " " << id << " (" << n << ")";
  }
  std::cerr << "; " << reader.errors().size() << " bad lines\n";
  return reader.errors().empty() ? 0 : 2;  // bad input, each line named above
}

int play(const std::string& path, const std::string& bus_spec, double speed, bool loop) {
  core::require_input_file(path);
  std::ifstream probe(path);
  if (!probe) throw core::InputError(path, "", "cannot open the log");
  probe.close();
  core::SteadyClock clock;
  auto bus = drivers::open_can_bus(bus_spec, clock);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  long sent = 0, failed = 0;
  std::size_t bad_lines = 0;
  do {
    std::ifstream in(path);
    drivers::CandumpReader reader(in, path);
    std::optional<double> first_s;
    const auto start = std::chrono::steady_clock::now();
    while (auto r = reader.next()) {
      if (g_stop) break;
      if (r->frame.error) continue;  // error frames are the controller's, not traffic
      if (!first_s) first_s = r->time_s;
      const auto due = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>((r->time_s - *first_s) / speed));
      std::this_thread::sleep_until(due);
      const auto st = bus->send(r->frame);
      if (st == drivers::CanStatus::kOk) {
        ++sent;
      } else {
        ++failed;
        std::cerr << "sleipnir: " << path << ":" << reader.line() << ": not sent: " << drivers::to_string(st) << "\n";
      }
    }
    for (const auto& e : reader.errors()) std::cerr << "sleipnir: " << e.what() << "\n";
    bad_lines = reader.errors().size();
  } while (loop && !g_stop);
  std::cerr << "played " << sent << " frames onto " << bus->name() << " (" << failed << " refused, " << bad_lines
            << " bad lines)\n";
  return failed > 0 ? 1 : bad_lines > 0 ? 2 : 0;  // the bus refused frames (I/O); the log had bad lines (input)
}

}  // namespace

CLI::App* register_can(CLI::App& app) {
  auto* can = app.add_subcommand("can", "CAN bus tools: record, decode and play candump logs; the actuator ECU fail-safe drill");
  can->require_subcommand(1);
  static drivers::CanOptions defaults;

  auto* rec = can->add_subcommand("record", "Record frames from a bus into a candump log");
  static std::string rec_bus, rec_out, rec_iface = defaults.log_interface;
  static double rec_duration_s = 0;
  static long rec_count = 0;
  rec->add_option("--bus", rec_bus, "socketcan:IFACE or slcan:DEVICE@BITRATE")->required();
  rec->add_option("-o,--output", rec_out, "candump log to write")->required();
  rec->add_option("--interface", rec_iface, "interface name written in the log")->capture_default_str();
  rec->add_option("--duration", rec_duration_s, "stop after this many seconds (0: until Ctrl-C)")->check(number_in(0.0));
  rec->add_option("--count", rec_count, "stop after this many frames (0: no limit)");
  rec->callback([] { exit_code = record(rec_bus, rec_out, rec_iface, rec_duration_s, rec_count); });

  auto* dec = can->add_subcommand("decode", "Decode a candump log through the DBC into JSON lines");
  static std::string dec_file, dec_dbc = defaults.dbc;
  dec->add_option("file", dec_file, "candump log")->required();
  dec->add_option("--dbc", dec_dbc, "DBC file")->capture_default_str();
  dec->callback([] { exit_code = decode(dec_file, dec_dbc); });

  auto* pl = can->add_subcommand("play", "Send a candump log onto a bus with its original timing");
  static std::string play_file, play_bus;
  static double play_speed = 1.0;
  static bool play_loop = false;
  pl->add_option("file", play_file, "candump log")->required();
  pl->add_option("--bus", play_bus, "socketcan:IFACE or slcan:DEVICE@BITRATE")->required();
  pl->add_option("--speed", play_speed, "time scale: 2 plays twice as fast")->check(positive_number());
  pl->add_flag("--loop", play_loop, "start again at the end until Ctrl-C");
  pl->callback([] { exit_code = play(play_file, play_bus, play_speed, play_loop); });
  return can;

}

}  // namespace sleipnir::apps
