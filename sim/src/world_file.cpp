#include "sleipnir/sim/world_file.hpp"

#include <fstream>
#include <sstream>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"

namespace sleipnir::sim {

namespace {

// One entry of `obstacles`; zero sizes mean "the kind's default".
struct ObstacleEntry {
  std::string kind = "trash_can";
  double east_m = 0.0, north_m = 0.0;
  double radius_m = 0.0, height_m = 0.0, length_m = 0.0, width_m = 0.0, yaw_rad = 0.0;
  double albedo = 0.0;

  static const core::ParamTable<ObstacleEntry>& params() {
    using O = ObstacleEntry;
    static const auto t =
        core::ParamTable<O>()
            .add(SLEIPNIR_PARAM(kind), "what the obstacle is", {"trash_can", "rock", "box", "post", "grass", "bush"})
            .add(SLEIPNIR_PARAM(east_m), "m", -1e6, 1e6, "footprint centre, ENU east")
            .add(SLEIPNIR_PARAM(north_m), "m", -1e6, 1e6, "footprint centre, ENU north")
            .add(SLEIPNIR_PARAM(radius_m), "m", 0.0, 20.0, "footprint radius (rock, post, bush; 0 = default)")
            .add(SLEIPNIR_PARAM(height_m), "m", 0.0, 20.0, "height (rock, box, post, grass, bush; 0 = default)")
            .add(SLEIPNIR_PARAM(length_m), "m", 0.0, 40.0, "box or grass patch length (0 = default)")
            .add(SLEIPNIR_PARAM(width_m), "m", 0.0, 40.0, "box or grass patch width (0 = default)")
            .add(SLEIPNIR_PARAM(yaw_rad), "rad", -7.0, 7.0, "box or grass patch orientation (its length side), CCW from east")
            .add(SLEIPNIR_PARAM(albedo), "", 0.0, 1.0, "diffuse reflectance (0 = default)");
    return t;
  }

  Obstacle make() const {
    auto pick = [](double v, double fallback) { return v > 0.0 ? v : fallback; };
    Obstacle o;
    if (kind == "trash_can") {
      o = trash_can(east_m, north_m);
    } else if (kind == "rock") {
      o = rock(east_m, north_m, pick(radius_m, 0.4), pick(height_m, 0.35));
    } else if (kind == "box") {
      o = box(east_m, north_m, pick(length_m, 0.8), pick(width_m, 0.6), pick(height_m, 0.6), yaw_rad);
    } else if (kind == "bush") {
      o = bush(east_m, north_m, pick(radius_m, 0.5), pick(height_m, 0.8));
    } else if (kind == "grass") {
      o = grass(east_m, north_m, pick(length_m, 3.0), pick(width_m, 2.0), pick(height_m, 0.5), yaw_rad);
    } else {
      o = post(east_m, north_m, pick(radius_m, 0.05), pick(height_m, 1.5));
    }
    if (albedo > 0.0) o.albedo = albedo;
    return o;
  }
};

std::string line_of(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? std::to_string(m.line + 1) : std::string();
}

}  // namespace

World parse_world(const std::string& yaml_text, const std::string& source) {
  // Read as a configuration is: a key given twice, a file too large or nested too deep is refused.
  const auto file = core::ConfigFile::parse(yaml_text, source);
  const YAML::Node root = file.root();
  WorldOptions options;
  std::vector<Obstacle> obstacles;
  if (root && !root.IsNull()) {
    if (!root.IsMap()) throw core::InputError(source, line_of(root), "a scene is a map with 'world' and 'obstacles'");
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (key == "world") {
        WorldOptions::params().apply(kv.second, options, source, "world");
      } else if (key == "obstacles") {
        if (!kv.second.IsSequence()) throw core::InputError(source, line_of(kv.second), "'obstacles' must be a list");
        int index = 0;
        for (const auto& item : kv.second) {
          ObstacleEntry e;
          ObstacleEntry::params().apply(item, e, source, "obstacles[" + std::to_string(index++) + "]");
          obstacles.push_back(e.make());
        }
      } else {
        throw core::InputError(source, line_of(kv.first), "unknown key '" + key + "'; known: world, obstacles");
      }
    }
  }
  try {
    return World(options, std::move(obstacles));
  } catch (const core::InputError& e) {
    throw core::InputError(source, e.position(), e.reason());
  }
}

World load_world(const std::string& path) {
  const core::ConfigFileLimits limits;  // a scene file is read as a configuration file is
  return parse_world(
      core::read_text_file(path, limits.max_bytes, "limits.max_config_bytes = " + std::to_string(limits.max_bytes) + " bytes"),
      path);
}

}  // namespace sleipnir::sim
