#include "sleipnir/drivers/gps_fix.hpp"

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
  auto put = [&](const char* key, const std::optional<double>& v) {
    if (v) j[key] = *v;
  };
  if (f.mode >= FixMode::k2D) {
    put("lat", f.latitude_deg);
    put("lon", f.longitude_deg);
  }
  if (f.mode >= FixMode::k3D) {
    put("altHAE", f.altitude_hae_m);
    put("altMSL", f.altitude_msl_m);
  }
  put("geoidSep", f.geoid_separation_m);
  put("speed", f.speed_mps);
  put("track", f.track_deg);
  put("climb", f.climb_mps);
  put("velN", f.velocity_north_mps);
  put("velE", f.velocity_east_mps);
  put("heading", f.heading_deg);
  put("epy", f.latitude_sigma_m);
  put("epx", f.longitude_sigma_m);
  put("epv", f.altitude_sigma_m);
  if (f.satellites_used) j["sats"] = *f.satellites_used;
  put("hdop", f.hdop);
  put("pdop", f.pdop);
  return j.dump();
}

}  // namespace sleipnir::drivers
