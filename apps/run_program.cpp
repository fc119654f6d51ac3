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
    // --help and --version exit 0; a bad option or value is bad input (exit status 2), its message
    // naming the option ("--max-disparity: Value 0 not in range 1 to 1024").
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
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
