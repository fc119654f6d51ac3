#include <exception>
#include <iostream>
#include <new>

#include <opencv2/core.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

int exit_code = 0;

std::vector<core::ParamInfo> vehicle_parameters() {
  return vehicle::VehicleConfig::params().describe(vehicle::VehicleConfig{});
}

namespace {

// CLI11's message as `source: reason`: its validators already say "--max-disparity: Value 0 not
// in range 1 to 1024"; the rest ("--bus is required", "The following arguments were not
// expected: x") are the command line's.
std::string command_line_message(const CLI::ParseError& e) {
  std::string what = e.what();
  const auto colon = what.find(": ");
  const bool named = colon != std::string::npos && colon > 0 && what.find(' ') > colon;
  return named ? what : "command line: " + what;
}

}  // namespace

int run_program(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "sleipnir: " << command_line_message(e) << "\n" << "Run with --help for more information.\n";
    return 2;
  } catch (const core::InputError& e) {
    std::cerr << "sleipnir: " << e.what() << "\n";
    return 2;
  } catch (const core::IoError& e) {
    std::cerr << "sleipnir: " << e.what() << "\n";
    return 1;
  } catch (const cv::Exception& e) {  // a command catches OpenCV's at the file it read; this is the last net
    std::cerr << "sleipnir: OpenCV: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "sleipnir: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "sleipnir: error: " << e.what() << "\n";
    return 1;
  }
  // What was printed must have reached its reader (a full disk or a closed pipe is not a success).
  std::cout.flush();
  if (!std::cout) {
    std::cerr << "sleipnir: stdout: cannot write\n";
    return 1;
  }
  return exit_code;
}

}  // namespace sleipnir::apps
