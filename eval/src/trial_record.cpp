#include "sleipnir/eval/trial_record.hpp"

#include <charconv>
#include <fstream>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"

namespace sleipnir::eval {

namespace fs = std::filesystem;

nlohmann::json TrialRecord::to_json() const {
  return {{"seed", seed},     {"config_id", config_id}, {"build", build}, {"host", host},
          {"wall_s", wall_s}, {"cpu_s", cpu_s},         {"summary", summary}};
}

TrialRecord TrialRecord::parse(const std::string& text, const std::string& source) {
  const auto j = parse_json_file_text(text, source);
  TrialRecord r;
  try {
    if (!j.is_object()) throw core::InputError(source, "", "not a trial record (a JSON object)");
    for (const char* key : {"seed", "config_id", "build", "wall_s", "cpu_s", "summary"}) {
      if (!j.contains(key)) throw core::InputError(source, "", fmt::format("not a whole trial record: no '{}'", key));
    }
    r.seed = j.at("seed").get<std::uint32_t>();
    r.config_id = j.at("config_id").get<std::string>();
    r.build = j.at("build").get<std::string>();
    r.host = j.value("host", std::string());
    r.wall_s = j.at("wall_s").get<double>();
    r.cpu_s = j.at("cpu_s").get<double>();
    r.summary = j.at("summary");
    if (!r.summary.is_object() || !r.summary.contains("succeeded") || !r.summary["succeeded"].is_boolean() ||
        r.summary.value("seed", std::uint32_t(r.seed) + 1) != r.seed) {
      throw core::InputError(source, "", "not a whole trial record: its summary has no 'succeeded' or another seed");
    }
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(source, "", std::string("not a trial record: ") + e.what());
  }
  return r;
}

fs::path trials_dir(const fs::path& dir) { return dir / "trials"; }
fs::path trial_file(const fs::path& dir, std::uint32_t seed) { return trials_dir(dir) / fmt::format("seed-{}.json", seed); }

std::optional<std::uint32_t> trial_file_seed(const fs::path& path) {
  const std::string name = path.filename().string();
  if (name.size() <= 10 || name.rfind("seed-", 0) != 0 || name.substr(name.size() - 5) != ".json") return std::nullopt;
  const std::string_view digits(name.data() + 5, name.size() - 10);
  std::uint32_t seed = 0;
  const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), seed);
  if (r.ec != std::errc() || r.ptr != digits.data() + digits.size() || digits.front() == '+') return std::nullopt;
  return seed;
}

void write_trial_record(const fs::path& dir, const TrialRecord& r) {
  core::write_text_atomically(trial_file(dir, r.seed), r.to_json().dump(1) + "\n");
}

TrialRecord read_trial_record(const fs::path& file, const CampaignManifest& m) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw core::InputError(file.string(), "", "cannot read the trial file");
  auto r = TrialRecord::parse(std::string((std::istreambuf_iterator<char>(in)), {}), file.string());
  r.file = file;
  const auto named = trial_file_seed(file);
  if (named && *named != r.seed) {
    throw core::InputError(file.string(), "", fmt::format("holds seed {}, not the seed {} of its name", r.seed, *named));
  }
  if (!m.seeds.contains(r.seed)) {
    throw core::InputError(file.string(), "", fmt::format("seed {} is not one of the campaign's seeds {}..{}", r.seed,
                                                          m.seeds.first, m.seeds.last()));
  }
  if (r.build != m.identity.build()) {
    throw core::InputError(file.string(), "", fmt::format("a trial of another build ({}; the campaign's: {})", r.build,
                                                          m.identity.build()));
  }
  if (r.config_id != m.identity.config_id()) {
    throw core::InputError(file.string(), "", fmt::format("a trial of another configuration (config_id {}; the campaign's: {})",
                                                          r.config_id, m.identity.config_id()));
  }
  return r;
}

}  // namespace sleipnir::eval
