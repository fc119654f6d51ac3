// `sleipnir sim merge DIR... --out OUT`: the report of a campaign run as shards (eval/campaign_merge.hpp,
// eval/campaign_report.hpp): checks that the folders hold one campaign and every seed once,
// writes OUT/summary.json and OUT/report.html from the trial files and never writes into them.
// Exit status 0 when every seed is there once, 3 when seeds are missing or duplicated (named),
// 2 for folders or trial files that are not of one campaign.

#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"
#include "sleipnir/eval/campaign_merge.hpp"
#include "sleipnir/eval/campaign_report.hpp"

namespace sleipnir::apps {

namespace {

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
  int closest = 5;
  bool json = false;
};

void run_merge(const MergeArgs& a) {
  std::vector<std::filesystem::path> dirs(a.dirs.begin(), a.dirs.end());
  const auto campaign = eval::read_campaign(dirs);
  eval::CampaignReportOptions options;
  options.closest_in_gallery = a.closest;
  const auto summary = eval::write_campaign_report(a.out, campaign, options);
  for (const auto& [seed, files] : campaign.duplicated) {
    std::string where;
    for (const auto& f : files) where += (where.empty() ? "" : ", ") + f.string();
    std::cerr << fmt::format("sim merge: seed {} is in more than one folder: {}\n", seed, where);
  }
  if (!campaign.missing.empty()) {
    std::cerr << fmt::format("sim merge: {} of {} seeds missing: {}\n", campaign.missing.size(), campaign.manifest.seeds.count,
                             eval::seed_list(campaign.missing));
  }
  if (a.json) {
    std::cout << eval::campaign_brief(summary).dump() << "\n";
  } else {
    std::cout << (campaign.complete() ? "" : "INCOMPLETE: ") << eval::campaign_line(summary)
              << fmt::format(" ({} folder{})\n", dirs.size(), dirs.size() == 1 ? "" : "s")
              << fmt::format("report: {}/report.html, summary.json\n", a.out);
  }
  exit_code = campaign.complete() ? 0 : 3;
}

}  // namespace

void register_sim_merge(CLI::App& sim) {
  static MergeArgs args;
  auto* cmd = sim.add_subcommand("merge", "Merge the folders of a campaign's shards into one report (summary.json, report.html)");
  cmd->add_option("dirs", args.dirs, "the campaign's folders (`sim --shard K/M --out DIR`; one shared folder, or one per shard)")
      ->required();
  cmd->add_option("--out", args.out, "report folder (may be a campaign folder; its trial files are never written)")->required();
  cmd->add_option("--closest", args.closest, "trials with the smallest closest approach in the gallery, beside every failed one")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_flag("--json", args.json, "print the summary (without per_trial and gallery) as one JSON object");
  cmd->callback([] { run_merge(args); });
}

}  // namespace sleipnir::apps
