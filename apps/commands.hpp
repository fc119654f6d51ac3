#pragma once
// Each subcommand of the sleipnir program registers itself on the CLI11 app; main.cpp lists them.
// A command's callback returns through `exit_code` so main can return it.
//
// Two groups, two libraries (apps/CMakeLists.txt): the vehicle's commands link nothing of the
// simulator (sleipnir-vehicle is built from them alone); the simulator's commands add sim/ and eval/.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "sleipnir/core/files.hpp"
#include "sleipnir/core/params.hpp"

namespace sleipnir::apps {

extern int exit_code;

/// A flag's number, finite and within [min, max] (above min when `min_exclusive`): CLI11's Range
/// and PositiveNumber let "nan" through. "--speed: nan is not a finite number" (exit status 2).
inline CLI::Validator number_in(double min, double max = std::numeric_limits<double>::max(), bool min_exclusive = false) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
        if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
        if (min_exclusive ? !(v > min) : !(v >= min)) return fmt::format("{} must be {} {}", text, min_exclusive ? "above" : "at least", min);
        if (v > max) return fmt::format("{} must be at most {}", text, max);
        return {};
      },
      "NUMBER");
}
inline CLI::Validator positive_number() { return number_in(0.0, std::numeric_limits<double>::max(), true); }
inline CLI::Validator finite_number() { return number_in(-std::numeric_limits<double>::max()); }

/// An input file named on the command line: "PATH: no such file" or "PATH: is a directory, not a
/// file" (core::InputError, exit status 2), before the command starts.
inline CLI::Validator input_file() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        core::require_input_file(path);
        return {};
      },
      "FILE");
}

// The vehicle's commands.
void register_route(CLI::App& app);
void register_gps(CLI::App& app);
CLI::App* register_can(CLI::App& app);  // returns `can` for the simulator's `can drill`
void register_stereo(CLI::App& app);
void register_calibrate(CLI::App& stereo);  // `sleipnir stereo calibrate`, in cmd_stereo_calibrate.cpp
void register_ground(CLI::App& stereo);     // `sleipnir stereo ground`, in cmd_stereo_ground.cpp
void register_vfh(CLI::App& app);
void register_replay(CLI::App& app);
void register_log(CLI::App& app);  // `sleipnir log check`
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

/// Parses the command line and runs the command. The exit status (README): 2 for bad input, the
/// command line's included (`source:position: reason`), 1 for an I/O failure (`path: reason`)
/// or another error, else the command's exit_code (3: a run that did not succeed).
int run_program(CLI::App& app, int argc, char** argv);

}  // namespace sleipnir::apps
