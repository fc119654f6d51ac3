// `sleipnir can drill`: the actuator ECU's fail-safe drill in lock-step simulation (eval/ecu_drill.hpp),
// drawn (drill.png), logged (drill.log, candump) and summarised (summary.json).

#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/drivers/can_options.hpp"
#include "sleipnir/drivers/candump.hpp"
#include "sleipnir/eval/ecu_drill.hpp"
#include "sleipnir/report/actuator_plot.hpp"
#include "sleipnir/report/track_plot.hpp"

namespace sleipnir::apps {

namespace {

int drill(const std::string& out_dir, const std::string& dbc_path, bool json) {
  const auto protocol = drivers::AtvProtocol::load(core::resolve_project_file(dbc_path).string());
  const auto d = eval::run_ecu_drill(protocol);
  std::filesystem::create_directories(out_dir);
  const std::string png = out_dir + "/drill.png", log = out_dir + "/drill.log";
  report::write_png(png, report::plot_actuator_trace(eval::drill_trace(d)));
  {
    std::ofstream out(log);
    drivers::CandumpWriter w(out);
    for (const auto& f : d.frames) w.write(f, "can0", f.timestamp_s);
  }
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  bool ok = true;
  for (const auto& e : d.events) {
    nlohmann::ordered_json j{{"t_s", e.t_s}, {"event", e.what}};
    if (e.expects_stop) {
      j["detect_s"] = e.detect_s;
      j["brake90_s"] = e.brake90_s;
      ok = ok && e.detect_s >= 0 && e.brake90_s >= 0;
    }
    events.push_back(j);
    if (!json) {
      std::cout << std::fixed;
      std::cout.precision(3);
      std::cout << e.t_s << " s  " << e.what;
      if (e.expects_stop) std::cout << ": stopping after " << e.detect_s << " s, 90 % brake after " << e.brake90_s << " s";
      std::cout << "\n";
    }
  }
  nlohmann::ordered_json summary{{"events", events}, {"frames", d.frames.size()}, {"picture", png}, {"log", log}};
  std::ofstream(out_dir + "/summary.json") << summary.dump(2) << "\n";
  if (json) {
    std::cout << summary.dump() << "\n";
  } else {
    std::cout << d.frames.size() << " frames in " << log << "; picture " << png << "\n";
  }
  return ok ? 0 : 3;
}

}  // namespace

void register_can_drill(CLI::App& can) {
  static drivers::CanOptions defaults;
  auto* dr = can.add_subcommand("drill", "Run the actuator ECU's fail-safe drill in lock-step simulation and draw it");
  static std::string drill_out = "can-drill", drill_dbc = defaults.dbc;
  static bool drill_json = false;
  dr->add_option("--out", drill_out, "folder for drill.png, drill.log (candump) and summary.json")->capture_default_str();
  dr->add_option("--dbc", drill_dbc, "DBC file")->capture_default_str();
  dr->add_flag("--json", drill_json, "print the summary as one JSON object");
  dr->callback([] { exit_code = drill(drill_out, drill_dbc, drill_json); });
}

}  // namespace sleipnir::apps
