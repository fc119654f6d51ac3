#pragma once
// A campaign's manifest, DIR/campaign.json: what makes its trials comparable (the configuration
// text, the route, the command-line options that change a trial, the build) and the seeds it
// covers. Every shard of one campaign writes the same manifest; a run refuses a folder holding
// another campaign's, and merge refuses folders whose manifests differ.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace sleipnir::eval {

/// The seeds of a campaign: first, first + 1, ..., first + count - 1, all within 32 bits.
struct SeedRange {
  std::uint32_t first = 1;
  std::uint32_t count = 1;

  std::uint32_t last() const { return first + (count - 1); }
  bool contains(std::uint32_t seed) const { return seed >= first && seed - first < count; }
  /// Refuses (core::InputError naming `source`) fewer than one trial, a negative first seed or a
  /// range whose last seed does not fit 32 bits.
  static SeedRange checked(std::int64_t first, std::int64_t count, const std::string& source);
};

/// A shard's share of a campaign: trial i (seed first + i) belongs to shard i mod count.
struct Shard {
  int index = 0;  // 0 .. count - 1 (a Slurm array's SLURM_ARRAY_TASK_ID)
  int count = 1;

  bool owns(std::uint32_t trial_index) const { return int(trial_index % std::uint32_t(count)) == index; }
  std::string to_string() const;  // "K/M"
  /// "K/M" with 0 <= K < M; anything else is refused (core::InputError naming `source`).
  static Shard parse(const std::string& text, const std::string& source);
};

/// What makes the trial of one seed the same trial wherever it runs.
struct CampaignIdentity {
  std::string config_text;  // the configuration file in effect ("": the defaults in code)
  std::string config_path;  // where it was read (for people; the text decides)
  std::string route;        // the route file as given
  std::string route_hash;   // of the driven section's RDDF text
  double from_station_m = 0.0;
  double distance_m = -1.0;  // < 0: to the end of the route
  nlohmann::json overrides = nlohmann::json::object();  // command-line options that change a trial (cans, perception, faults)
  nlohmann::json versions = nlohmann::json::object();   // record::build_versions(): sleipnir, source revision, libraries, compiler

  /// 16 hex digits over everything but the versions: equal for the same configuration, route and options.
  std::string config_id() const;
  /// The versions on one line ("sleipnir 0.1.0, source 5852fc10499e, opencv 4.6.0, ...").
  std::string build() const;
};

struct CampaignManifest {
  CampaignIdentity identity;
  SeedRange seeds;
  std::string program;  // the program that ran it (for the rerun command; not compared)

  nlohmann::json to_json() const;
  /// Refuses text that is not a whole manifest, naming `source` (and the byte for broken JSON).
  static CampaignManifest parse(const std::string& text, const std::string& source);
  /// DIR/campaign.json, or nullopt when the folder has none.
  static std::optional<CampaignManifest> read(const std::filesystem::path& dir);
  /// Writes DIR/campaign.json atomically.
  void write(const std::filesystem::path& dir) const;

  /// What differs from `other`, in words ("the configuration text", "the build (A vs B)",
  /// "the seeds (1..300 vs 1..100)"); "" when they are the same campaign.
  std::string difference(const CampaignManifest& other) const;
  /// The one command that reruns the trial of `seed` alone, reading the configuration from
  /// `config_file` (a copy of config_text) and writing its report to `out`.
  std::string rerun_command(std::uint32_t seed, const std::string& config_file, const std::string& out) const;
};

/// DIR/campaign.json.
std::filesystem::path manifest_path(const std::filesystem::path& dir);

/// 16 hex digits of a 64-bit FNV-1a hash of `text` (identity, not security).
std::string text_hash(const std::string& text);

/// `word` quoted for a POSIX shell where it needs it.
std::string shell_quoted(const std::string& word);

/// Parses `text` as one JSON value; refuses broken or truncated text naming `source` and the byte.
nlohmann::json parse_json_file_text(const std::string& text, const std::string& source);

}  // namespace sleipnir::eval
