// sleipnir: GPS waypoint driving with stereo vision for an off-road vehicle.
// Thin: it parses the command line and hands each subcommand to the modules.

#include <exception>
#include <iostream>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"

namespace sleipnir::apps {
int exit_code = 0;
}

int main(int argc, char** argv) {
  CLI::App app{"sleipnir: GPS route-corridor driving with stereo obstacle avoidance"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "sleipnir 0.1.0");

  sleipnir::apps::register_route(app);
  sleipnir::apps::register_sim(app);
  sleipnir::apps::register_config(app);
  sleipnir::apps::register_gps(app);
  sleipnir::apps::register_can(app);
  sleipnir::apps::register_stereo(app);
  sleipnir::apps::register_vfh(app);
  sleipnir::apps::register_render(app);
  sleipnir::apps::register_replay(app);
  sleipnir::apps::register_drive(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const sleipnir::core::InputError& e) {
    std::cerr << "sleipnir: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sleipnir: error: " << e.what() << "\n";
    return 1;
  }
  return sleipnir::apps::exit_code;
}
