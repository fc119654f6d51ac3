#include "config_registry.hpp"

#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/sim/world.hpp"

namespace sleipnir::apps {

namespace {
template <class Options>
void append(std::vector<core::ParamInfo>& out, const std::string& section) {
  auto info = Options::params().describe(Options{}, section);
  out.insert(out.end(), info.begin(), info.end());
}
}  // namespace

std::vector<core::ParamInfo> all_parameters() {
  std::vector<core::ParamInfo> out;
  // Sections of config/*.yaml, in the order a person reads them. Add a line per options struct.
  append<sim::StereoCameraOptions>(out, "sim.camera");
  append<sim::WorldOptions>(out, "sim.world");
  return out;
}

}  // namespace sleipnir::apps
