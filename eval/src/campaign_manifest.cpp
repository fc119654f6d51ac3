#include "sleipnir/eval/campaign_manifest.hpp"

#include <charconv>
#include <fstream>
#include <limits>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"

namespace sleipnir::eval {

namespace fs = std::filesystem;

namespace {
constexpr const char* kFormat = "sleipnir-campaign-1";

template <typename T>
T field(const nlohmann::json& j, const char* key, const std::string& source) {
  if (!j.is_object() || !j.contains(key)) throw core::InputError(source, "", fmt::format("no '{}'", key));
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw core::InputError(source, "", fmt::format("'{}' has the wrong type", key));
  }
}
}  // namespace

SeedRange SeedRange::checked(std::int64_t first, std::int64_t count, const std::string& source) {
  constexpr std::int64_t kMax = std::numeric_limits<std::uint32_t>::max();
  if (count < 1) throw core::InputError(source, "", fmt::format("{} trials: a campaign needs at least one", count));
  if (first < 0 || first > kMax) {
    throw core::InputError(source, "", fmt::format("seed {} is outside [0, {}]", first, kMax));
  }
  if (count - 1 > kMax - first) {
    throw core::InputError(source, "", fmt::format("seeds {} .. {} run past the largest seed {} ({} trials from seed {})",
                                                   first, first + count - 1, kMax, count, first));
  }
  return {std::uint32_t(first), std::uint32_t(count)};
}

std::string Shard::to_string() const { return fmt::format("{}/{}", index, count); }

Shard Shard::parse(const std::string& text, const std::string& source) {
  const auto slash = text.find('/');
  auto number = [&](std::string_view s, int& out) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
  };
  Shard s;
  if (slash == std::string::npos || !number(std::string_view(text).substr(0, slash), s.index) ||
      !number(std::string_view(text).substr(slash + 1), s.count)) {
    throw core::InputError(source, "", fmt::format("'{}' is not K/M (shard K of M, 0 <= K < M)", text));
  }
  if (s.count < 1) throw core::InputError(source, "", fmt::format("'{}': a campaign has at least one shard (M >= 1)", text));
  if (s.index < 0 || s.index >= s.count) {
    throw core::InputError(source, "", fmt::format("'{}': shard {} does not exist among {} (0 <= K < M, K counts from 0)",
                                                   text, s.index, s.count));
  }
  return s;
}

std::string text_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::string shell_quoted(const std::string& w) {
  const bool plain = !w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                                       "@%+=:,./-_") == std::string::npos;
  if (plain) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

nlohmann::json parse_json_file_text(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const bool cut = e.byte >= text.size();
    throw core::InputError(source, fmt::format("byte {}", e.byte),
                           cut ? fmt::format("the JSON ends early after {} bytes (a truncated file?)", text.size())
                               : std::string("not valid JSON"));
  }
}

std::string CampaignIdentity::config_id() const {
  const nlohmann::json j = {{"config_text", config_text}, {"route_hash", route_hash}, {"from_station_m", from_station_m},
                            {"distance_m", distance_m}, {"overrides", overrides}};
  return text_hash(j.dump());
}

std::string CampaignIdentity::build() const {
  std::string s;
  for (const auto& [k, v] : versions.items()) {
    if (!s.empty()) s += ", ";
    s += k + " " + (v.is_string() ? v.get<std::string>() : v.dump());
  }
  return s;
}

nlohmann::json CampaignManifest::to_json() const {
  const auto& i = identity;
  return {{"format", kFormat},
          {"config_id", i.config_id()},
          {"build", i.build()},
          {"first_seed", seeds.first},
          {"trials", seeds.count},
          {"route", i.route},
          {"route_hash", i.route_hash},
          {"from_station_m", i.from_station_m},
          {"distance_m", i.distance_m},
          {"overrides", i.overrides},
          {"versions", i.versions},
          {"config_path", i.config_path},
          {"config_text", i.config_text},
          {"program", program}};
}

CampaignManifest CampaignManifest::parse(const std::string& text, const std::string& source) {
  const auto j = parse_json_file_text(text, source);
  if (!j.is_object() || j.value("format", std::string()) != kFormat) {
    throw core::InputError(source, "", fmt::format("not a campaign manifest (no \"format\": \"{}\")", kFormat));
  }
  CampaignManifest m;
  auto& i = m.identity;
  i.config_text = field<std::string>(j, "config_text", source);
  i.config_path = field<std::string>(j, "config_path", source);
  i.route = field<std::string>(j, "route", source);
  i.route_hash = field<std::string>(j, "route_hash", source);
  i.from_station_m = field<double>(j, "from_station_m", source);
  i.distance_m = field<double>(j, "distance_m", source);
  i.overrides = field<nlohmann::json>(j, "overrides", source);
  i.versions = field<nlohmann::json>(j, "versions", source);
  m.seeds = SeedRange::checked(field<std::int64_t>(j, "first_seed", source), field<std::int64_t>(j, "trials", source),
                               source);
  m.program = j.value("program", std::string());
  if (field<std::string>(j, "config_id", source) != i.config_id()) {
    throw core::InputError(source, "", "config_id does not match the configuration it holds (the file was edited?)");
  }
  return m;
}

fs::path manifest_path(const fs::path& dir) { return dir / "campaign.json"; }

std::optional<CampaignManifest> CampaignManifest::read(const fs::path& dir) {
  const auto p = manifest_path(dir);
  if (!fs::exists(p)) return std::nullopt;
  std::ifstream in(p, std::ios::binary);
  if (!in) throw core::InputError(p.string(), "", "cannot read the file");
  return parse(std::string((std::istreambuf_iterator<char>(in)), {}), p.string());
}

void CampaignManifest::write(const fs::path& dir) const {
  core::write_text_atomically(manifest_path(dir), to_json().dump(2) + "\n");
}

std::string CampaignManifest::difference(const CampaignManifest& o) const {
  const auto &a = identity, &b = o.identity;
  if (a.config_text != b.config_text) {
    return fmt::format("the configuration text (from {} vs {})", a.config_path.empty() ? "the defaults" : a.config_path,
                       b.config_path.empty() ? "the defaults" : b.config_path);
  }
  if (a.route_hash != b.route_hash || a.from_station_m != b.from_station_m || a.distance_m != b.distance_m) {
    return fmt::format("the route ({} from {} m for {} m vs {} from {} m for {} m)", a.route, a.from_station_m,
                       a.distance_m, b.route, b.from_station_m, b.distance_m);
  }
  if (a.overrides != b.overrides) return fmt::format("the options ({} vs {})", a.overrides.dump(), b.overrides.dump());
  if (a.versions != b.versions) return fmt::format("the build ({} vs {})", a.build(), b.build());
  if (seeds.first != o.seeds.first || seeds.count != o.seeds.count) {
    return fmt::format("the seeds ({}..{} vs {}..{})", seeds.first, seeds.last(), o.seeds.first, o.seeds.last());
  }
  return "";
}

std::string CampaignManifest::rerun_command(std::uint32_t seed, const std::string& config_file, const std::string& out) const {
  const auto& i = identity;
  std::string c = shell_quoted(program.empty() ? std::string("sleipnir") : program) + " sim --route " + shell_quoted(i.route);
  if (i.from_station_m > 0.0) c += fmt::format(" --from-station {}", i.from_station_m);
  if (i.distance_m >= 0.0) c += fmt::format(" --distance {}", i.distance_m);
  if (i.overrides.contains("cans")) c += fmt::format(" --cans {}", i.overrides["cans"].get<int>());
  if (i.overrides.contains("perception")) c += " --perception " + shell_quoted(i.overrides["perception"].get<std::string>());
  if (i.overrides.contains("faults")) c += " --faults " + shell_quoted(i.overrides["faults"].get<std::string>());
  if (i.overrides.contains("gps")) c += " --gps " + shell_quoted(i.overrides["gps"].get<std::string>());
  if (i.overrides.contains("course")) c += " --course " + shell_quoted(i.overrides["course"].get<std::string>());
  c += " --config " + shell_quoted(config_file) + fmt::format(" --seed {} --out ", seed) + shell_quoted(out);
  return c;
}

}  // namespace sleipnir::eval
