// Fuzzes the configuration as the program reads it: any text is either the whole configuration
// (the root tables eval::SimConfig and vehicle::VehicleConfig, every section read into its struct,
// ranges checked, no key given twice, within the size and nesting limits) or a core::InputError
// naming the file, never a crash; the same for a vfh rig file.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sleipnir/core/error.hpp"
#include "sleipnir/eval/sim_config.hpp"
#include "sleipnir/perception/contour_rig.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto file = core::ConfigFile::parse(text, "fuzz.yaml");
    const auto config = eval::sim_config(file);
    if (!(config.site_visit().physics_dt_s > 0.0)) std::abort();  // ranges were checked
    const auto vehicle = vehicle::vehicle_config(file);
    if (!(vehicle.limits.max_image_pixels >= 1) || !(vehicle.record.flush_period_s >= 0.0)) std::abort();
  } catch (const core::InputError& e) {
    if (std::string(e.what()).rfind("fuzz.yaml", 0) != 0) std::abort();
  }
  try {
    const auto rig = perception::parse_contour_rig(text, "rig.yaml");
    if (!(rig.stereo.width_px > 0 && rig.stereo.baseline_m > 0.0)) std::abort();
  } catch (const core::InputError& e) {
    if (std::string(e.what()).rfind("rig.yaml", 0) != 0) std::abort();
  }
  return 0;
}
