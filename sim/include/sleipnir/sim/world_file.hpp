#pragma once
// A scene file: the world's options and its obstacles, in YAML, for `sleipnir render` and tests.
//
//   world:                      # WorldOptions (the keys `sleipnir config` lists under sim.world)
//     sun_elevation_rad: 0.5
//   obstacles:
//     - {kind: trash_can, east_m: 12.0, north_m: 1.0}
//     - {kind: rock, east_m: 8.0, north_m: -2.0, radius_m: 0.4, height_m: 0.3}
//     - {kind: box, east_m: 15.0, north_m: 3.0, length_m: 0.8, width_m: 0.6, height_m: 0.6, yaw_rad: 0.3}
//     - {kind: post, east_m: 20.0, north_m: -1.0}
//
// Sizes left out take the kind's defaults (sim::trash_can, rock, box, post). Bad input is refused
// with core::InputError naming the file, the line and the key.

#include <string>

#include "sleipnir/sim/world.hpp"

namespace sleipnir::sim {

/// Parses scene YAML; `source` names it in messages.
World parse_world(const std::string& yaml_text, const std::string& source);
/// Reads and parses a scene file.
World load_world(const std::string& path);

}  // namespace sleipnir::sim
