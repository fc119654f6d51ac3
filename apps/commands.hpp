#pragma once
// Each subcommand of the sleipnir program registers itself on the CLI11 app; main.cpp lists them.
// A command's callback returns through `exit_code` so main can return it.

#include <CLI/CLI.hpp>

namespace sleipnir::apps {

extern int exit_code;

void register_route(CLI::App& app);
void register_sim(CLI::App& app);
void register_sim_table2(CLI::App& sim);  // `sleipnir sim table2`, in cmd_sim_table2.cpp
void register_sim_bench(CLI::App& sim);   // `sleipnir sim bench`, in cmd_sim_bench.cpp
void register_config(CLI::App& app);
void register_gps(CLI::App& app);
void register_can(CLI::App& app);
void register_stereo(CLI::App& app);
void register_calibrate(CLI::App& stereo);  // `sleipnir stereo calibrate`, in cmd_stereo_calibrate.cpp
void register_vfh(CLI::App& app);
void register_render(CLI::App& app);
void register_replay(CLI::App& app);
void register_drive(CLI::App& app);

}  // namespace sleipnir::apps
