// Fuzzes the route import (GPX, KML, GeoJSON, QGC WPL 110): any text is a route or an InputError,
// and a route is one the RDDF reader and the corridor accept.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sleipnir/core/error.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/route_import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir::navigation;
  const std::string text(reinterpret_cast<const char*>(data), size);
  ImportedRoute r;
  try {
    r = import_route(text, "fuzz");
  } catch (const sleipnir::core::InputError&) {
    return 0;
  }
  if (r.route.waypoints.size() < 2) std::abort();
  try {
    const Corridor c(parse_rddf(format_rddf(r.route), "fuzz.rddf"));
    if (!(c.length_m() >= 0.0)) std::abort();
  } catch (const sleipnir::core::InputError&) {
    // a route the RDDF reader refuses (numbers past its field widths) is not one import may give
    std::abort();
  }
  return 0;
}
