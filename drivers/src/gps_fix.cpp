#include "sleipnir/drivers/gps_fix.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "sleipnir/drivers/gps_time.hpp"

namespace sleipnir::drivers {

int gpsd_status(FixQuality q) {
  switch (q) {
    case FixQuality::kDgps: return 2;
    case FixQuality::kRtkFixed: return 3;
    case FixQuality::kRtkFloat: return 4;
    case FixQuality::kDeadReckoning: return 5;
    case FixQuality::kSimulated: return 8;
    default: return 0;
  }
}

std::string tpv_json(const GpsFix& f) {
  nlohmann::ordered_json j;
  j["class"] = "TPV";
  if (const int s = gpsd_status(f.quality); s != 0 && f.mode >= FixMode::k2D) j["status"] = s;
  j["mode"] = static_cast<int>(f.mode);
  if (f.time_utc_s) j["time"] = iso8601_utc(*f.time_utc_s);
  // Rounded as gpsd prints them: 1e-9 degree (0.1 mm), 0.1 mm heights, mm/s speeds.
  auto put = [&](const char* key, const std::optional<double>& v, double resolution) {
    if (v) j[key] = std::round(*v / resolution) * resolution;
  };
  if (f.mode >= FixMode::k2D) {
    put("lat", f.latitude_deg, 1e-9);
    put("lon", f.longitude_deg, 1e-9);
  }
  if (f.mode >= FixMode::k3D) {
    put("altHAE", f.altitude_hae_m, 1e-4);
    put("altMSL", f.altitude_msl_m, 1e-4);
  }
  put("geoidSep", f.geoid_separation_m, 1e-3);
  put("speed", f.speed_mps, 1e-3);
  put("track", f.track_deg, 1e-4);
  put("climb", f.climb_mps, 1e-3);
  put("velN", f.velocity_north_mps, 1e-3);
  put("velE", f.velocity_east_mps, 1e-3);
  put("heading", f.heading_deg, 1e-4);
  put("epy", f.latitude_sigma_m, 1e-3);
  put("epx", f.longitude_sigma_m, 1e-3);
  put("epv", f.altitude_sigma_m, 1e-3);
  if (f.satellites_used) j["sats"] = *f.satellites_used;
  put("hdop", f.hdop, 1e-2);
  put("pdop", f.pdop, 1e-2);
  return j.dump();
}

}  // namespace sleipnir::drivers
