// sleipnir: GPS waypoint driving with stereo vision for an off-road vehicle.
// Thin: it parses the command line and hands each subcommand to the modules. Built twice: as
// `sleipnir`, every command; with SLEIPNIR_VEHICLE_ONLY as `sleipnir-vehicle`, the vehicle's
// commands alone, which link no simulator code.

#include "commands.hpp"

int main(int argc, char** argv) {
  namespace apps = sleipnir::apps;
  CLI::App app{"sleipnir: GPS route-corridor driving with stereo obstacle avoidance"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "sleipnir 0.1.0");

  apps::register_route(app);
#ifndef SLEIPNIR_VEHICLE_ONLY
  apps::register_sim(app);
  apps::register_config(app, apps::sim_parameters);
#else
  apps::register_config(app, apps::vehicle_parameters);
#endif
  apps::register_gps(app);
  auto* can = apps::register_can(app);
#ifndef SLEIPNIR_VEHICLE_ONLY
  apps::register_can_drill(*can);
#else
  (void)can;
#endif
  apps::register_stereo(app);
  apps::register_vfh(app);
#ifndef SLEIPNIR_VEHICLE_ONLY
  apps::register_render(app);
#endif
  apps::register_replay(app);
  apps::register_log(app);
  apps::register_drive(app);
  return apps::run_program(app, argc, argv);
}
