// Fuzzes the configuration reader: any text is either the whole configuration (the root table
// eval::SimConfig, every section read into its struct, ranges checked) or a core::InputError naming the file, never a crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sleipnir/core/error.hpp"
#include "sleipnir/eval/sim_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto file = core::ConfigFile::parse(text, "fuzz.yaml");
    const auto config = eval::sim_config(file);
    if (!(config.site_visit().physics_dt_s > 0.0)) std::abort();  // ranges were checked
  } catch (const core::InputError& e) {
    if (std::string(e.what()).rfind("fuzz.yaml", 0) != 0) std::abort();
  }
  return 0;
}
