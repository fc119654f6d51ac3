#pragma once
// What one input may cost: each limit has a name, a default that fits a 24 GB machine with room
// to spare (BENCHMARKS.md, "Input limits", measures the largest input each default accepts), and
// is checked before the work starts, so an input beyond it is refused at once with the limit
// named ("big.png: 400000000 pixels is more than limits.max_image_pixels = 100000000").
//
// `limits` is a top-level section of the configuration (vehicle/vehicle_config.hpp). A
// configuration file is read under the defaults of max_config_bytes and max_config_depth (it
// cannot raise the limits it is read under); its `limits` govern what is read after it.

#include <cstdint>
#include <string>

#include "sleipnir/core/params.hpp"

namespace sleipnir::core {

struct InputLimits {
  int max_image_pixels = 100'000'000;  // 10000 x 10000: an image to match, a disparity, a frame
  int max_route_waypoints = 1'000'000;
  int max_config_bytes = int(ConfigFileLimits{}.max_bytes);  // 4 MiB; the shipped configuration is 40 KB
  int max_config_depth = ConfigFileLimits{}.max_depth;        // 32; the shipped configuration nests 5

  ConfigFileLimits config_file() const { return {std::uint64_t(max_config_bytes), max_config_depth}; }

  static const ParamTable<InputLimits>& params() {
    using O = InputLimits;
    static const auto t =
        ParamTable<O>()
            .add(SLEIPNIR_PARAM(max_image_pixels), "px", 1, 1'000'000'000,
                 "largest image read (width x height), refused from its header before it is decoded")
            .add(SLEIPNIR_PARAM(max_route_waypoints), "waypoints", 2, 100'000'000,
                 "longest route read (RDDF lines), refused before it is parsed")
            .add(SLEIPNIR_PARAM(max_config_bytes), "bytes", 1024, 1'000'000'000,
                 "largest configuration file, refused before it is parsed (files are read under the default)")
            .add(SLEIPNIR_PARAM(max_config_depth), "levels", 2, 400,
                 "deepest nesting of maps and lists in a configuration file (files are read under the default)");
    return t;
  }
};

}  // namespace sleipnir::core
