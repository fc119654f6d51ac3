#include <exception>
#include <iostream>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

int exit_code = 0;

std::vector<core::ParamInfo> vehicle_parameters() {
  return vehicle::VehicleConfig::params().describe(vehicle::VehicleConfig{});
}

int run_program(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const core::InputError& e) {
    std::cerr << "sleipnir: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sleipnir: error: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}

}  // namespace sleipnir::apps
