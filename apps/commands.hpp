#pragma once
// Each subcommand of the sleipnir program registers itself on the CLI11 app; main.cpp lists them.
// A command's callback returns through `exit_code` so main can return it.
//
// Two groups, two libraries (apps/CMakeLists.txt): the vehicle's commands link nothing of the
// simulator (sleipnir-vehicle is built from them alone); the simulator's commands add sim/ and eval/.

#include <vector>

#include <CLI/CLI.hpp>

#include "sleipnir/core/params.hpp"

namespace sleipnir::apps {

extern int exit_code;

// The vehicle's commands.
void register_route(CLI::App& app);
void register_gps(CLI::App& app);
CLI::App* register_can(CLI::App& app);  // returns `can` for the simulator's `can drill`
void register_stereo(CLI::App& app);
void register_calibrate(CLI::App& stereo);  // `sleipnir stereo calibrate`, in cmd_stereo_calibrate.cpp
void register_vfh(CLI::App& app);
void register_replay(CLI::App& app);
void register_drive(CLI::App& app);
void register_log(CLI::App& app);  // `sleipnir log mcap`
/// `sleipnir config`: `parameters` lists the program's root table (the vehicle's, or the simulator's).
void register_config(CLI::App& app, std::vector<core::ParamInfo> (*parameters)());
std::vector<core::ParamInfo> vehicle_parameters();

// The simulator's commands.
void register_sim(CLI::App& app);
void register_sim_table2(CLI::App& sim);  // `sleipnir sim table2`, in cmd_sim_table2.cpp
void register_sim_bench(CLI::App& sim);   // `sleipnir sim bench`, in cmd_sim_bench.cpp
void register_sim_merge(CLI::App& sim);   // `sleipnir sim merge`, in cmd_sim_merge.cpp
void register_render(CLI::App& app);
void register_can_drill(CLI::App& can);   // `sleipnir can drill`, in cmd_can_drill.cpp
std::vector<core::ParamInfo> sim_parameters();

/// Parses the command line and runs the command: 0, or 2 for bad input (source:position: reason),
/// 1 for another failure, or the command's exit_code.
int run_program(CLI::App& app, int argc, char** argv);

}  // namespace sleipnir::apps
