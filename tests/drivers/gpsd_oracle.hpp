#pragma once
// gpsd's decoded output (.chk) as the oracle for our decoders: TPV lines, one per epoch (gpsd
// writes several TPVs per epoch as sentences arrive; the last one for each time is complete).

#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/gps_time.hpp"
#include "sleipnir/drivers/gpsd_capture.hpp"

namespace sleipnir::testing {

/// The last TPV of each distinct "time" in a .chk file, in file order of first appearance.
inline std::vector<nlohmann::json> gpsd_epochs(const std::string& chk_path) {
  std::ifstream in(chk_path);
  std::vector<nlohmann::json> out;
  std::map<std::string, std::size_t> index;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("{\"class\":\"TPV\"", 0) != 0) continue;
    auto j = nlohmann::json::parse(line);
    if (!j.contains("time")) continue;
    const std::string t = j["time"];
    if (auto it = index.find(t); it != index.end()) {
      out[it->second] = j;
    } else {
      index[t] = out.size();
      out.push_back(j);
    }
  }
  return out;
}

/// The NMEA lines gpsd echoed (the sentences it accepted), in order.
inline std::vector<std::string> gpsd_echoed_sentences(const std::string& chk_path) {
  std::ifstream in(chk_path);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && (line[0] == '$' || line[0] == '!')) out.push_back(line);
  }
  return out;
}

struct Decoded {
  std::vector<drivers::GpsFix> fixes;
  drivers::GpsDecodeSummary summary;
  std::vector<std::string> sentences;
};

inline Decoded decode_capture(const std::string& path, drivers::GpsDecoderOptions options = {}) {
  const auto capture = drivers::read_gpsd_capture(path);
  drivers::GpsDecoder decoder(options);
  decoder.nmea().record_sentences(true);
  if (capture.date) {
    decoder.nmea().set_assumed_date(std::stoi(capture.date->substr(0, 4)), std::stoi(capture.date->substr(5, 2)),
                                    std::stoi(capture.date->substr(8, 2)));
  }
  Decoded d;
  decoder.push(capture.bytes, d.fixes);
  decoder.flush(d.fixes);
  d.summary = decoder.summary();
  d.sentences = decoder.nmea().recorded();
  return d;
}

}  // namespace sleipnir::testing
