// `sleipnir config`: every parameter the stack reads, with its unit, default and range.

#include <iostream>

#include "commands.hpp"
#include "config_registry.hpp"

namespace sleipnir::apps {

void register_config(CLI::App& app) {
  auto* cmd = app.add_subcommand("config", "List every configuration parameter with its unit, default and range");
  static bool json = false;
  cmd->add_flag("--json", json, "One JSON object per parameter");
  cmd->callback([] {
    for (const auto& p : all_parameters()) {
      if (json) {
        std::cout << nlohmann::json{{"key", p.key}, {"unit", p.unit}, {"default", p.default_value},
                                    {"range", p.range}, {"doc", p.doc}}
                         .dump()
                  << "\n";
      } else {
        std::cout << p.key << " = " << p.default_value << (p.unit.empty() ? "" : " " + p.unit)
                  << (p.range.empty() ? "" : "  " + p.range) << "  # " << p.doc << "\n";
      }
    }
  });
}

}  // namespace sleipnir::apps
