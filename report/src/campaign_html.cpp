#include "sleipnir/report/campaign_html.hpp"

#include <fstream>
#include <string>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::report {

void write_campaign_html(const std::filesystem::path& dir, const nlohmann::json& s) {
  std::ofstream out(dir / "report.html");
  if (!out) throw core::InputError((dir / "report.html").string(), "", "cannot write the report");
  auto num = [](const nlohmann::json& v, const char* fmtspec) {
    return v.is_number() ? fmt::format(fmt::runtime(fmtspec), v.get<double>()) : std::string("-");
  };
  out << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>sleipnir site-visit trials</title>\n"
         "<style>body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:collapse}"
         "td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}th{background:#f3f3f3}"
         ".fail{background:#fdd}.ok{background:#dfd}img{max-width:100%;border:1px solid #ddd}"
         ".trial{margin:28px 0;border-top:2px solid #888;padding-top:8px}.pics{display:flex;flex-wrap:wrap;gap:8px}"
         ".pics img{max-height:360px}</style></head><body>\n";
  out << "<h1>Site-visit trials</h1>\n<table><tr><th>trials</th><th>succeeded</th><th>success rate</th><th>collisions</th>"
         "<th>corridor exits</th><th>min clearance (m)</th><th>mean speed (m/s)</th></tr>\n";
  out << fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr></table>\n",
                     s["trials"].get<int>(), s["succeeded"].get<int>(), num(s["success_rate"], "{:.3f}"),
                     s["collisions"].get<int>(), s["corridor_exits"].get<int>(), num(s["min_clearance_m"], "{:.2f}"),
                     num(s["mean_speed_mps"], "{:.2f}"));
  out << "<h2>Per trial</h2>\n<table><tr><th>seed</th><th>result</th><th>time (s)</th><th>distance (m)</th>"
         "<th>mean speed (m/s)</th><th>max |offset| (m)</th><th>collisions</th><th>exits</th><th>min clearance (m)</th>"
         "<th>max position error (m)</th></tr>\n";
  for (const auto& t : s["per_trial"]) {
    const bool ok = t["succeeded"].get<bool>();
    out << fmt::format("<tr class=\"{}\"><td><a href=\"#seed{}\">{}</a></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                       "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                       ok ? "ok" : "fail", t["seed"].get<int>(), t["seed"].get<int>(), ok ? "succeeded" : "failed",
                       num(t["time_s"], "{:.1f}"), num(t["distance_m"], "{:.1f}"), num(t["mean_speed_mps"], "{:.2f}"),
                       num(t["max_abs_lateral_offset_m"], "{:.2f}"), t["collisions"].get<int>(),
                       t["corridor_exits"].get<int>(), num(t["min_clearance_m"], "{:.2f}"),
                       num(t["max_position_error_m"], "{:.2f}"));
  }
  out << "</table>\n";
  for (const auto& t : s["per_trial"]) {
    const int seed = t["seed"].get<int>();
    out << fmt::format("<div class=\"trial\" id=\"seed{0}\"><h3>Trial seed {0}</h3><div class=\"pics\">"
                       "<img src=\"track_{0}.png\" alt=\"track over the corridor\">", seed);
    if (std::filesystem::exists(dir / fmt::format("depth_{}.png", seed))) {
      out << fmt::format("<img src=\"depth_{0}.png\" alt=\"depth frame with the can nearest in view\">"
                         "<img src=\"polar_{0}.png\" alt=\"polar histogram with the can nearest in view\">", seed);
    }
    out << "</div></div>\n";
  }
  out << "</body></html>\n";
}

}  // namespace sleipnir::report
