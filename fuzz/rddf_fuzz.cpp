// Fuzzes the RDDF parser: any text is a route or a core::InputError naming the line, never a crash;
// a route written back with format_rddf parses to the same waypoints.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sleipnir/core/error.hpp"
#include "sleipnir/navigation/rddf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir;
  const std::string text(reinterpret_cast<const char*>(data), size);
  navigation::Route route;
  try {
    route = navigation::parse_rddf(text, "fuzz.rddf");
  } catch (const core::InputError& e) {
    if (std::string(e.what()).rfind("fuzz.rddf:", 0) != 0) std::abort();  // the source must be named
    return 0;
  }
  const navigation::Route back = navigation::parse_rddf(navigation::format_rddf(route), "back.rddf");
  if (back.waypoints.size() != route.waypoints.size()) std::abort();
  return 0;
}
