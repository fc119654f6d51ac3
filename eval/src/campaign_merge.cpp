#include "sleipnir/eval/campaign_merge.hpp"

#include <algorithm>
#include <map>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::eval {

namespace fs = std::filesystem;

MergedCampaign read_campaign(const std::vector<fs::path>& dirs) {
  MergedCampaign m;
  if (dirs.empty()) throw core::InputError("merge", "", "no campaign folder given");
  std::map<std::uint32_t, std::vector<TrialRecord>> by_seed;
  bool first = true;
  for (const auto& dir : dirs) {
    if (!fs::is_directory(dir)) throw core::InputError(dir.string(), "", "not a folder");
    for (const auto& earlier : m.dirs) {
      std::error_code ec;
      if (fs::equivalent(dir, earlier, ec)) throw core::InputError(dir.string(), "", "given twice");
    }
    const auto manifest = CampaignManifest::read(dir);
    if (!manifest) throw core::InputError(manifest_path(dir).string(), "", "no campaign manifest: not a campaign folder");
    if (first) {
      m.manifest = *manifest;
      first = false;
    } else if (const auto diff = manifest->difference(m.manifest); !diff.empty()) {
      throw core::InputError(manifest_path(dir).string(), "",
                             fmt::format("another campaign than {}: {} differs", manifest_path(dirs.front()).string(), diff));
    }
    m.dirs.push_back(dir);
    if (!fs::is_directory(trials_dir(dir))) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(trials_dir(dir))) {
      if (e.is_regular_file() && trial_file_seed(e.path())) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      auto r = read_trial_record(f, m.manifest);
      by_seed[r.seed].push_back(std::move(r));
    }
  }
  for (std::uint32_t i = 0; i < m.manifest.seeds.count; ++i) {
    const std::uint32_t seed = m.manifest.seeds.first + i;
    const auto it = by_seed.find(seed);
    if (it == by_seed.end()) {
      m.missing.push_back(seed);
      continue;
    }
    if (it->second.size() > 1) {
      std::vector<fs::path> where;
      for (const auto& r : it->second) where.push_back(r.file);
      m.duplicated.emplace_back(seed, where);
    }
    m.trials.push_back(it->second.front());
  }
  return m;
}

std::string seed_list(const std::vector<std::uint32_t>& seeds, std::size_t max_items) {
  std::string s;
  std::size_t items = 0, i = 0;
  for (; i < seeds.size() && items < max_items; ++items) {
    std::size_t j = i;
    while (j + 1 < seeds.size() && seeds[j + 1] == seeds[j] + 1) ++j;
    if (!s.empty()) s += ", ";
    s += j >= i + 2 ? fmt::format("{}..{}", seeds[i], seeds[j]) : fmt::format("{}", seeds[i]);
    if (j == i + 1) s += fmt::format(", {}", seeds[j]);
    i = j + 1;
  }
  if (i < seeds.size()) s += fmt::format(" and {} more", seeds.size() - i);
  return s;
}

}  // namespace sleipnir::eval
