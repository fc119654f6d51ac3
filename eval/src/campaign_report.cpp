#include "sleipnir/eval/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/eval/campaign_statistics.hpp"
#include "sleipnir/report/campaign_html.hpp"
#include "sleipnir/report/histogram_plot.hpp"
#include "sleipnir/report/track_plot.hpp"

namespace sleipnir::eval {

namespace fs = std::filesystem;

namespace {

double number_or_nan(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> column(const std::vector<TrialRecord>& trials, const char* key) {
  std::vector<double> v;
  for (const auto& t : trials) v.push_back(number_or_nan(t.summary, key));
  return v;
}

fs::path absolute_or_given(const fs::path& p) {
  std::error_code ec;
  const auto a = fs::absolute(p, ec);
  return ec ? p : a.lexically_normal();
}

// A picture of the trial's, if it wrote one: its file in the trial's folder.
fs::path trial_picture(const TrialRecord& t, const char* kind) {
  return t.file.parent_path() / fmt::format("{}_{}.png", kind, t.seed);
}

}  // namespace

nlohmann::json campaign_summary(const MergedCampaign& c, const fs::path& out, const CampaignReportOptions& o) {
  const auto& m = c.manifest;
  const auto& trials = c.trials;
  int succeeded = 0, collisions = 0, exits = 0;
  double distance_m = 0.0, speed = 0.0, cpu_total = 0.0, wall_total = 0.0;
  double min_clear = std::numeric_limits<double>::infinity();
  nlohmann::json per = nlohmann::json::array(), failures = nlohmann::json::array();
  for (const auto& t : trials) {
    const auto& s = t.summary;
    succeeded += t.succeeded();
    collisions += s.value("collisions", 0);
    exits += s.value("corridor_exits", 0);
    distance_m += s.value("distance_m", 0.0);
    speed += s.value("mean_speed_mps", 0.0);
    if (const double mc = number_or_nan(s, "min_clearance_m"); std::isfinite(mc)) min_clear = std::min(min_clear, mc);
    cpu_total += t.cpu_s;
    wall_total += t.wall_s;
    auto row = s;
    row["wall_s"] = t.wall_s;
    row["cpu_s"] = t.cpu_s;
    row["host"] = t.host;
    per.push_back(row);
    if (!t.succeeded()) {
      failures.push_back({{"seed", t.seed},
                          {"stop_reason", s.value("stop_reason", std::string())},
                          {"collisions", s.value("collisions", 0)},
                          {"corridor_exits", s.value("corridor_exits", 0)},
                          {"faults_ok", s.value("faults_ok", true)}});
    }
  }
  const int n = int(trials.size());
  const double km = distance_m / 1000.0;

  std::vector<std::uint32_t> duplicated;
  for (const auto& d : c.duplicated) duplicated.push_back(d.first);
  nlohmann::json folders = nlohmann::json::array();
  for (const auto& d : c.dirs) folders.push_back(absolute_or_given(d).string());

  nlohmann::json j;
  j["partial"] = !c.complete() || o.interrupted;
  j["interrupted"] = o.interrupted;
  j["missing_seeds"] = c.missing;
  j["duplicated_seeds"] = duplicated;
  j["campaign"] = {{"first_seed", m.seeds.first},
                   {"trials", m.seeds.count},
                   {"config_id", m.identity.config_id()},
                   {"build", m.identity.build()},
                   {"route", m.identity.route},
                   {"from_station_m", m.identity.from_station_m},
                   {"distance_m", m.identity.distance_m},
                   {"overrides", m.identity.overrides},
                   {"config_path", m.identity.config_path},
                   {"folders", folders}};
  j["route"] = m.identity.route;
  j["first_seed"] = m.seeds.first;
  j["trials"] = n;
  j["succeeded"] = succeeded;
  j["failed"] = n - succeeded;
  j["success_rate"] = n > 0 ? double(succeeded) / n : 0.0;
  j["success_rate_wilson95"] = wilson_interval(succeeded, n).to_json();
  j["distance_km"] = km;
  j["collisions"] = collisions;
  j["collisions_per_km"] = poisson_rate_interval(collisions, km).to_json();
  j["corridor_exits"] = exits;
  j["corridor_exits_per_km"] = poisson_rate_interval(exits, km).to_json();
  j["min_clearance_m"] = std::isfinite(min_clear) ? nlohmann::json(min_clear) : nlohmann::json(nullptr);
  j["mean_speed_mps"] = n > 0 ? speed / n : 0.0;
  j["distributions"] = {{"closest_approach_m", distribution_json(column(trials, "min_clearance_m"))},
                        {"max_abs_lateral_offset_m", distribution_json(column(trials, "max_abs_lateral_offset_m"))},
                        {"min_boundary_distance_m", distribution_json(column(trials, "min_boundary_distance_m"))},
                        {"time_s", distribution_json(column(trials, "time_s"))}};
  std::vector<double> wall, cpu;
  for (const auto& t : trials) {
    wall.push_back(t.wall_s);
    cpu.push_back(t.cpu_s);
  }
  j["cost"] = {{"wall_s", distribution_json(wall)},
               {"cpu_s", distribution_json(cpu)},
               {"wall_s_total", wall_total},
               {"cpu_s_total", cpu_total},
               {"cpu_h_total", cpu_total / 3600.0}};
  j["histograms"] = {{"closest_approach_m", "closest_approach.png"}, {"max_abs_lateral_offset_m", "lateral_offset.png"}};
  j["failures"] = failures;

  // The gallery: every failed trial, then the closest of the others.
  std::vector<const TrialRecord*> order;
  std::set<std::uint32_t> chosen;
  for (const auto& t : trials) {
    if (!t.succeeded()) {
      order.push_back(&t);
      chosen.insert(t.seed);
    }
  }
  std::vector<const TrialRecord*> by_clearance;
  for (const auto& t : trials) {
    if (!chosen.count(t.seed) && std::isfinite(number_or_nan(t.summary, "min_clearance_m"))) by_clearance.push_back(&t);
  }
  std::stable_sort(by_clearance.begin(), by_clearance.end(), [](const TrialRecord* a, const TrialRecord* b) {
    return number_or_nan(a->summary, "min_clearance_m") < number_or_nan(b->summary, "min_clearance_m");
  });
  for (int k = 0; k < o.closest_in_gallery && k < int(by_clearance.size()); ++k) order.push_back(by_clearance[std::size_t(k)]);
  const auto config_copy = (absolute_or_given(out) / "campaign.yaml").string();
  nlohmann::json gallery = nlohmann::json::array();
  for (const auto* t : order) {
    const auto& s = t->summary;
    const double mc = number_or_nan(s, "min_clearance_m");
    std::string why;
    if (t->succeeded()) {
      why = fmt::format("closest approach {:.2f} m", mc);
    } else {
      std::vector<std::string> what;
      const int hits = s.value("collisions", 0), trial_exits = s.value("corridor_exits", 0);
      const auto stop = s.value("stop_reason", std::string("?"));
      if (hits > 0) what.push_back(fmt::format("{} collision(s), closest approach {:.2f} m", hits, mc));
      // What was hit and when (a harder course's trial file says: obstacles[].hit_t_s).
      if (s.contains("obstacles") && s["obstacles"].is_array()) {
        for (const auto& ob : s["obstacles"]) {
          if (!ob.is_object() || !ob.contains("hit_t_s") || !ob["hit_t_s"].is_number()) continue;
          what.push_back(fmt::format("hit a {} {:.2f} m across and {:.2f} m tall at {:.1f} s", ob.value("kind", std::string("?")),
                                     2.0 * ob.value("radius_m", 0.0), ob.value("height_m", 0.0), ob["hit_t_s"].get<double>()));
        }
      }
      if (trial_exits > 0) what.push_back(fmt::format("{} corridor exit(s)", trial_exits));
      if (!s.value("faults_ok", true)) what.push_back("a fault not answered as required");
      if (!s.value("completed", false)) {
        std::string where = "did not finish: " + stop;
        if (s.contains("distance_m") && s.contains("route_length_m")) {
          where += fmt::format(" after {:.0f} m of {:.0f} m", s.value("distance_m", 0.0), s.value("route_length_m", 0.0));
        }
        const double standing = s.contains("course") && s["course"].is_object() ? s["course"].value("standing_s", 0.0) : 0.0;
        if (standing > 0.0) where += fmt::format(", standing {:.0f} s", standing);
        if (s.contains("course") && s["course"].is_object() && s["course"].contains("stood_before")) {
          const auto& sb = s["course"]["stood_before"];
          where += fmt::format(", stood {:.1f} m before {} {:.2f} m tall", sb.value("distance_m", 0.0), sb.value("kind", std::string("?")),
                               sb.value("height_m", 0.0));
        }
        what.push_back(where);
      }
      why = "failed: " + fmt::format("{}", fmt::join(what, "; "));
    }
    nlohmann::json pictures = nlohmann::json::array();
    for (const char* kind : {"track", "depth", "polar", "faults"}) {
      if (fs::exists(trial_picture(*t, kind))) pictures.push_back(fmt::format("gallery/{}_{}.png", kind, t->seed));
    }
    gallery.push_back({{"seed", t->seed},
                       {"why", why},
                       {"succeeded", t->succeeded()},
                       {"min_clearance_m", s.contains("min_clearance_m") ? s["min_clearance_m"] : nlohmann::json(nullptr)},
                       {"pictures", pictures},
                       {"command", m.rerun_command(t->seed, config_copy, fmt::format("rerun-{}", t->seed))}});
  }
  j["gallery"] = gallery;
  j["per_trial"] = per;
  return j;
}

nlohmann::json write_campaign_report(const fs::path& out, const MergedCampaign& c, const CampaignReportOptions& o) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw core::InputError(out.string(), "", "cannot create the report folder: " + ec.message());
  for (const auto& d : c.dirs) {
    const auto trials = fs::weakly_canonical(trials_dir(d), ec), o_abs = fs::weakly_canonical(out, ec);
    const auto rel = o_abs.lexically_relative(trials);
    if (!rel.empty() && *rel.begin() != "..") {
      throw core::InputError(out.string(), "", fmt::format("is inside the trials folder {}: a merge never writes there",
                                                           trials_dir(d).string()));
    }
  }
  auto summary = campaign_summary(c, out, o);
  core::write_text_atomically(out / "campaign.yaml", c.manifest.identity.config_text);
  fs::create_directories(out / "gallery", ec);
  for (const auto& entry : summary["gallery"]) {
    const auto seed = entry["seed"].get<std::uint32_t>();
    const auto t = std::find_if(c.trials.begin(), c.trials.end(), [&](const TrialRecord& r) { return r.seed == seed; });
    for (const char* kind : {"track", "depth", "polar", "faults"}) {
      const auto from = trial_picture(*t, kind);
      if (!fs::exists(from)) continue;
      const auto to = out / "gallery" / from.filename();
      fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
      if (ec) throw core::InputError(to.string(), "", "cannot copy the picture: " + ec.message());
    }
  }
  // The distributions' pictures.
  const auto& d = summary["distributions"];
  auto marks = [](const nlohmann::json& dist, std::vector<report::HistogramMark> extra) {
    if (dist.value("n", 0) > 0) {
      for (const char* p : {"p5", "p50", "p95"}) extra.push_back({dist[p].get<double>(), fmt::format("{} {:.2f}", p, dist[p].get<double>())});
    }
    return extra;
  };
  report::HistogramOptions closest;
  closest.title = "Closest approach of each trial (footprint to the nearest can)";
  closest.x_label = "closest approach (m)";
  closest.marks = marks(d["closest_approach_m"], {{0.0, "collision", true}});
  report::write_png((out / "closest_approach.png").string(),
                    report::histogram_picture(column(c.trials, "min_clearance_m"), closest));
  report::HistogramOptions lateral;
  lateral.title = "Largest |lateral offset| from the centreline in each trial";
  lateral.x_label = "max |lateral offset| (m)";
  lateral.marks = marks(d["max_abs_lateral_offset_m"], {});
  report::write_png((out / "lateral_offset.png").string(),
                    report::histogram_picture(column(c.trials, "max_abs_lateral_offset_m"), lateral));
  core::write_text_atomically(out / "summary.json", summary.dump(2) + "\n");
  report::write_campaign_html(out, summary);
  return summary;
}

nlohmann::json campaign_brief(const nlohmann::json& summary) {
  nlohmann::json brief = summary;
  brief.erase("per_trial");
  brief.erase("gallery");
  return brief;
}

std::string campaign_line(const nlohmann::json& summary) {
  const auto& w = summary.at("success_rate_wilson95");
  const auto& clearance = summary.at("min_clearance_m");
  return fmt::format("{} of {} trials succeeded ({:.1f} %, 95 % interval [{:.1f}, {:.1f}] %); collisions {}; "
                     "corridor exits {}; {:.2f} km; closest approach {}; mean speed {:.2f} m/s",
                     summary.at("succeeded").get<int>(), summary.at("trials").get<int>(),
                     100.0 * w.at("estimate").get<double>(), 100.0 * w.at("lower").get<double>(),
                     100.0 * w.at("upper").get<double>(), summary.at("collisions").get<int>(),
                     summary.at("corridor_exits").get<int>(), summary.at("distance_km").get<double>(),
                     clearance.is_number() ? fmt::format("{:.2f} m", clearance.get<double>()) : std::string("-"),
                     summary.at("mean_speed_mps").get<double>());
}

}  // namespace sleipnir::eval
