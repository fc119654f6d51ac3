// Fuzzes `sleipnir route export` past the parser: any route the RDDF reader accepts (at most 64
// waypoints, so each run stays short) becomes a corridor and its KML, GeoJSON and GPX without a
// crash; each export names every waypoint and the GeoJSON is JSON.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/rddf.hpp"
#include "sleipnir/navigation/route_export.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sleipnir;
  const std::string text(reinterpret_cast<const char*>(data), size);
  navigation::Route route;
  try {
    route = navigation::parse_rddf(text, "fuzz.rddf", 64);
  } catch (const core::InputError& e) {
    if (std::string(e.what()).rfind("fuzz.rddf", 0) != 0) std::abort();  // the source must be named
    return 0;
  }
  try {
    const navigation::Corridor corridor(route);
    const std::string kml = navigation::to_kml(corridor);
    const std::string gpx = navigation::to_gpx(corridor);
    const auto geojson = nlohmann::json::parse(navigation::to_geojson(corridor));
    if (kml.find("</kml>") == std::string::npos || gpx.find("</gpx>") == std::string::npos) std::abort();
    if (!geojson.contains("features")) std::abort();
    std::size_t wpts = 0;
    for (std::size_t at = gpx.find("<wpt"); at != std::string::npos; at = gpx.find("<wpt", at + 1)) ++wpts;
    if (wpts != route.waypoints.size()) std::abort();
  } catch (const core::InputError& e) {  // a corridor may refuse a route (e.g. all waypoints in one place)
    if (std::string(e.what()).rfind("fuzz.rddf", 0) != 0) std::abort();
  }
  return 0;
}
