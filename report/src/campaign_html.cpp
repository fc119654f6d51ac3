#include "sleipnir/report/campaign_html.hpp"

#include <string>

#include <fmt/format.h>

#include "sleipnir/core/files.hpp"

namespace sleipnir::report {

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string num(const nlohmann::json& v, const char* spec) {
  return v.is_number() ? fmt::format(fmt::runtime(spec), v.get<double>()) : std::string("-");
}

std::string str(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

std::string seeds_text(const nlohmann::json& seeds) {
  std::string s;
  int shown = 0;
  for (const auto& x : seeds) {
    if (shown++ == 30) return s + fmt::format(" and {} more", seeds.size() - 30);
    s += (s.empty() ? "" : ", ") + x.dump();
  }
  return s;
}

std::string interval(const nlohmann::json& i, const char* spec) {
  return fmt::format("{} <span class=\"b\">[{}, {}]</span>", num(i["estimate"], spec), num(i["lower"], spec),
                     num(i["upper"], spec));
}

}  // namespace

void write_campaign_html(const std::filesystem::path& dir, const nlohmann::json& s) {
  std::string h;
  h += "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>sleipnir site-visit campaign</title>\n<style>"
       "body{font-family:sans-serif;margin:24px;color:#222;max-width:1500px}"
       "table{border-collapse:collapse;margin:8px 0 18px}td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}"
       "th{background:#f3f3f3}td.l,th.l{text-align:left}.fail{background:#fdd}.ok{background:#dfd}"
       ".b{color:#666}.partial{background:#fff3cd;border:1px solid #e0b000;padding:8px 12px;margin:10px 0}"
       ".complete{background:#e7f5e7;border:1px solid #6a6;padding:8px 12px;margin:10px 0}"
       "img{max-width:100%;border:1px solid #ddd}.trial{margin:22px 0;border-top:2px solid #888;padding-top:6px}"
       ".pics{display:flex;flex-wrap:wrap;gap:8px}.pics img{max-height:340px}"
       "code{background:#f4f4f4;padding:3px 6px;display:block;white-space:pre-wrap;word-break:break-all;font-size:12px}"
       ".hist{display:flex;flex-wrap:wrap;gap:12px}.hist img{width:680px}.meta td{text-align:left}</style></head><body>\n";
  const auto& c = s["campaign"];
  const int planned = c.value("trials", 0), trials = s.value("trials", 0);
  h += fmt::format("<h1>Site-visit campaign: {} trials, seeds {} .. {}</h1>\n", planned, c.value("first_seed", 0),
                   c.value("first_seed", 0) + std::max(0, planned - 1));
  if (s.value("partial", false)) {
    h += fmt::format("<div class=\"partial\"><b>Partial:</b> {} of {} trials{}.", trials, planned,
                     s.value("interrupted", false) ? " (the run was interrupted)" : "");
    if (!s["missing_seeds"].empty()) h += " Missing seeds: " + seeds_text(s["missing_seeds"]) + ".";
    if (!s["duplicated_seeds"].empty()) h += " Seeds in more than one folder: " + seeds_text(s["duplicated_seeds"]) + ".";
    h += " The figures below are over the trials that finished.</div>\n";
  } else {
    h += fmt::format("<div class=\"complete\">Complete: every one of the {} seeds once.</div>\n", planned);
  }
  h += "<table class=\"meta\">";
  h += fmt::format("<tr><th class=\"l\">route</th><td>{}{}</td></tr>", esc(str(c, "route")),
                   c.value("distance_m", -1.0) >= 0.0
                       ? fmt::format(" (from station {} m, {} m)", c.value("from_station_m", 0.0), c.value("distance_m", 0.0))
                       : std::string());
  h += fmt::format("<tr><th class=\"l\">options</th><td>{}</td></tr>", esc(c["overrides"].dump()));
  h += fmt::format("<tr><th class=\"l\">configuration</th><td>{} (config_id {}; the text: <a href=\"campaign.yaml\">campaign.yaml</a>)</td></tr>",
                   esc(str(c, "config_path").empty() ? std::string("the defaults") : str(c, "config_path")),
                   esc(str(c, "config_id")));
  h += fmt::format("<tr><th class=\"l\">build</th><td>{}</td></tr></table>\n", esc(str(c, "build")));

  h += "<h2>Outcome</h2>\n<p class=\"b\">Intervals are two-sided 95 %: the success rate's is Wilson's score interval; "
       "the rates per km are exact Poisson (Garwood) bounds over the distance driven.</p>\n<table>"
       "<tr><th>trials</th><th>succeeded</th><th>failed</th><th>success rate [95 %]</th><th>distance (km)</th>"
       "<th>collisions</th><th>per km [95 %]</th><th>corridor exits</th><th>per km [95 %]</th>"
       "<th>min clearance (m)</th><th>mean speed (m/s)</th></tr>\n";
  h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                   "<td>{}</td><td>{}</td></tr></table>\n",
                   trials, s.value("succeeded", 0), s.value("failed", 0), interval(s["success_rate_wilson95"], "{:.4f}"),
                   num(s["distance_km"], "{:.2f}"), s.value("collisions", 0), interval(s["collisions_per_km"], "{:.3f}"),
                   s.value("corridor_exits", 0), interval(s["corridor_exits_per_km"], "{:.3f}"),
                   num(s["min_clearance_m"], "{:.2f}"), num(s["mean_speed_mps"], "{:.2f}"));
  const double lower = s["success_rate_wilson95"].value("lower", 0.0);
  h += fmt::format("<p>With 95 % confidence at least <b>{:.2f} %</b> of trials like these succeed (the failure rate is at most "
                   "{:.2f} %).</p>\n", 100.0 * lower, 100.0 * (1.0 - lower));

  h += "<h2>Distributions</h2>\n<table><tr><th class=\"l\">per trial</th><th>n</th><th>min</th><th>p1</th><th>p5</th>"
       "<th>p10</th><th>median</th><th>p90</th><th>p95</th><th>p99</th><th>max</th><th>mean</th></tr>\n";
  auto dist_row = [&](const char* name, const nlohmann::json& d) {
    h += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td>", name, d.value("n", 0));
    for (const char* k : {"min", "p1", "p5", "p10", "p50", "p90", "p95", "p99", "max", "mean"}) {
      h += "<td>" + (d.contains(k) ? num(d[k], "{:.2f}") : std::string("-")) + "</td>";
    }
    h += "</tr>\n";
  };
  const auto& d = s["distributions"];
  dist_row("closest approach (m)", d["closest_approach_m"]);
  dist_row("max |lateral offset| (m)", d["max_abs_lateral_offset_m"]);
  dist_row("min boundary distance (m)", d["min_boundary_distance_m"]);
  dist_row("time (s, simulated)", d["time_s"]);
  const auto& cost = s["cost"];
  dist_row("wall-clock time (s)", cost["wall_s"]);
  dist_row("CPU time (s)", cost["cpu_s"]);
  h += fmt::format("</table>\n<p class=\"b\">CPU in all: {:.2f} h ({:.0f} s) over {} trials; the CPU time is the trial's own "
                   "thread.</p>\n",
                   cost.value("cpu_h_total", 0.0), cost.value("cpu_s_total", 0.0), trials);
  h += "<div class=\"hist\">";
  for (const auto& [key, png] : s["histograms"].items()) {
    h += fmt::format("<img src=\"{}\" alt=\"histogram of {}\">", esc(png.get<std::string>()), esc(key));
  }
  h += "</div>\n";

  h += fmt::format("<h2>Gallery: {} failed, the closest of the others</h2>\n", s.value("failed", 0));
  if (s["gallery"].empty()) h += "<p>No trial failed and none passed an obstacle.</p>\n";
  for (const auto& g : s["gallery"]) {
    const int seed = g["seed"].get<int>();
    h += fmt::format("<div class=\"trial\" id=\"seed{0}\"><h3 class=\"{1}\">Seed {0}: {2}</h3><div class=\"pics\">", seed,
                     g["succeeded"].get<bool>() ? "" : "fail", esc(g["why"].get<std::string>()));
    for (const auto& p : g["pictures"]) {
      h += fmt::format("<img src=\"{0}\" alt=\"{0}\">", esc(p.get<std::string>()));
    }
    h += fmt::format("</div><p>Rerun it alone:</p><code>{}</code></div>\n", esc(g["command"].get<std::string>()));
  }

  h += fmt::format("<h2>Per trial</h2>\n<details{}><summary>{} trials</summary>\n", trials <= 60 ? " open" : "", trials);
  h += "<table><tr><th>seed</th><th>result</th><th class=\"l\">stop</th><th>time (s)</th><th>distance (m)</th>"
       "<th>mean speed (m/s)</th><th>max |offset| (m)</th><th>collisions</th><th>exits</th><th>closest (m)</th>"
       "<th>max position error (m)</th><th>wall (s)</th><th>CPU (s)</th></tr>\n";
  for (const auto& t : s["per_trial"]) {
    const bool ok = t.value("succeeded", false);
    const int seed = t["seed"].get<int>();
    bool in_gallery = false;
    for (const auto& g : s["gallery"]) in_gallery = in_gallery || g["seed"].get<int>() == seed;
    h += fmt::format("<tr class=\"{}\"><td>{}</td><td>{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                     "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     ok ? "ok" : "fail",
                     in_gallery ? fmt::format("<a href=\"#seed{0}\">{0}</a>", seed) : std::to_string(seed),
                     ok ? "succeeded" : "failed", esc(str(t, "stop_reason")), num(t["time_s"], "{:.1f}"),
                     num(t["distance_m"], "{:.1f}"), num(t["mean_speed_mps"], "{:.2f}"),
                     num(t["max_abs_lateral_offset_m"], "{:.2f}"), t.value("collisions", 0), t.value("corridor_exits", 0),
                     num(t["min_clearance_m"], "{:.2f}"), num(t["max_position_error_m"], "{:.2f}"), num(t["wall_s"], "{:.1f}"),
                     num(t["cpu_s"], "{:.1f}"));
  }
  h += "</table></details>\n</body></html>\n";
  core::write_text_atomically(dir / "report.html", h);
}

}  // namespace sleipnir::report
