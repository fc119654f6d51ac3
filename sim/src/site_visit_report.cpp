#include "sleipnir/sim/site_visit_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/units.hpp"
#include "sleipnir/sim/fault_plot.hpp"
#include "sleipnir/sim/track_plot.hpp"

namespace sleipnir::sim {

cv::Mat polar_histogram_picture(const std::vector<double>& values, const std::vector<unsigned char>& masked,
                                double heading_rad, double chosen_rad, bool chosen, double target_rad, int size) {
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Point c(size / 2, size / 2);
  const double r0 = size * 0.12, r1 = size * 0.45;
  double peak = 1.0;
  for (double v : values) peak = std::max(peak, v);
  const double top = std::log10(1.0 + peak);
  // Screen angle of an ENU direction: the vehicle's heading points up.
  auto screen = [&](double enu_rad, double r) {
    const double a = enu_rad - heading_rad + std::numbers::pi / 2;
    return cv::Point(int(std::lround(c.x + r * std::cos(a))), int(std::lround(c.y - r * std::sin(a))));
  };
  const int n = int(values.size());
  for (int k = 0; k < n; ++k) {
    const double w = 2 * std::numbers::pi / n;
    const double len = r0 + (r1 - r0) * std::log10(1.0 + std::max(0.0, values[k])) / top;
    const bool blocked = !masked.empty() && masked[std::size_t(k)] != 0;
    std::vector<cv::Point> wedge{screen(k * w - w / 2, r0), screen(k * w - w / 2, len), screen(k * w + w / 2, len),
                                 screen(k * w + w / 2, r0)};
    cv::fillConvexPoly(img, wedge, blocked ? cv::Scalar(90, 90, 230) : cv::Scalar(120, 200, 120), cv::LINE_AA);
  }
  cv::circle(img, c, int(r0), cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
  cv::circle(img, c, int(r1), cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  cv::arrowedLine(img, c, screen(target_rad, r1), cv::Scalar(0, 190, 255), 2, cv::LINE_AA, 0, 0.06);
  if (chosen) cv::arrowedLine(img, c, screen(chosen_rad, r1 * 0.9), cv::Scalar(0, 0, 0), 3, cv::LINE_AA, 0, 0.08);
  cv::putText(img, "forward", {c.x - 30, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  cv::putText(img, "black: chosen  orange: corridor target", {8, size - 26}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  cv::putText(img, "red: blocked sectors  green: free (log scale)", {8, size - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  return img;
}

cv::Mat depth_picture(const cv::Mat& reference_view, const perception::DisparityImage& disparity, bool transposed) {
  cv::Mat view = reference_view;
  if (transposed && !view.empty()) cv::transpose(reference_view, view);
  cv::Mat grey;
  if (view.empty()) {
    grey = cv::Mat(disparity.disparity.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  } else {
    cv::cvtColor(view, grey, cv::COLOR_GRAY2BGR);
  }
  double max_d = 1.0;
  for (int v = 0; v < disparity.disparity.rows; ++v) {
    for (int u = 0; u < disparity.disparity.cols; ++u) {
      const float d = disparity.disparity.at<float>(v, u);
      if (std::isfinite(d)) max_d = std::max(max_d, double(d));
    }
  }
  cv::Mat colour(disparity.disparity.size(), CV_8UC3, cv::Scalar(90, 0, 90));  // purple: no disparity
  cv::Mat lut(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) lut.at<uchar>(0, i) = uchar(i);
  cv::Mat map;
  cv::applyColorMap(lut, map, cv::COLORMAP_JET);
  for (int v = 0; v < colour.rows; ++v) {
    for (int u = 0; u < colour.cols; ++u) {
      const float d = disparity.disparity.at<float>(v, u);
      if (std::isfinite(d) && d > 0) colour.at<cv::Vec3b>(v, u) = map.at<cv::Vec3b>(0, std::clamp(int(d / max_d * 255), 0, 255));
    }
  }
  if (grey.size() != colour.size()) cv::resize(grey, grey, colour.size());
  cv::Mat out;
  cv::hconcat(grey, colour, out);
  cv::putText(out, fmt::format("disparity: red near ({:.0f} px), blue far, purple unknown", max_d), {8, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

void write_trial_pictures(const std::filesystem::path& dir, const navigation::Corridor& corridor,
                          const SiteVisitResult& r, bool transposed_camera) {
  std::vector<TrackSample> track;
  for (const auto& s : r.track) track.push_back(s.truth);
  TrackPlotOptions plot;
  plot.title = fmt::format("seed {}: {}, {} collision(s), min clearance {:.2f} m, exits {}", r.summary.seed,
                           r.summary.succeeded() ? "succeeded" : "FAILED", r.summary.collisions, r.summary.min_clearance_m,
                           r.summary.route.corridor_exits);
  for (const auto& o : r.summary.obstacles) plot.obstacles.push_back({{o.east_m, o.north_m}, o.radius_m, to_string(o.kind)});
  const auto seed = r.summary.seed;
  cv::imwrite((dir / fmt::format("track_{}.png", seed)).string(), plot_track(corridor, track, plot));
  if (!r.summary.faults.empty()) {
    cv::imwrite((dir / fmt::format("faults_{}.png", seed)).string(), plot_fault_response(r));  // fault_plot.hpp
  }
  if (r.closest.t_s >= 0.0 && !r.closest.disparity.disparity.empty()) {
    cv::imwrite((dir / fmt::format("depth_{}.png", seed)).string(),
                depth_picture(r.closest.left, r.closest.disparity, transposed_camera));
    const auto& d = r.closest.decision;
    cv::imwrite((dir / fmt::format("polar_{}.png", seed)).string(),
                polar_histogram_picture(r.closest.histogram, d ? d->vfh.masked : std::vector<unsigned char>{},
                                        r.closest.pose.yaw_rad, d ? d->heading_rad : 0.0, d.has_value(),
                                        d ? d->target_heading_rad : r.closest.pose.yaw_rad));
  }
}

nlohmann::json campaign_summary(const std::vector<SiteVisitSummary>& trials) {
  int succeeded = 0, collisions = 0, exits = 0;
  double min_clear = std::numeric_limits<double>::infinity(), speed = 0.0;
  nlohmann::json per = nlohmann::json::array();
  for (const auto& t : trials) {
    succeeded += t.succeeded();
    collisions += t.collisions;
    exits += t.route.corridor_exits;
    min_clear = std::min(min_clear, t.min_clearance_m);
    speed += t.route.mean_speed_mps;
    per.push_back(t.to_json());
  }
  const double n = std::max<std::size_t>(trials.size(), 1);
  return {{"trials", trials.size()},
          {"succeeded", succeeded},
          {"success_rate", succeeded / n},
          {"collisions", collisions},
          {"corridor_exits", exits},
          {"min_clearance_m", std::isfinite(min_clear) ? nlohmann::json(min_clear) : nlohmann::json(nullptr)},
          {"mean_speed_mps", speed / n},
          {"per_trial", per}};
}

void write_report_html(const std::filesystem::path& dir, const nlohmann::json& s) {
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

}  // namespace sleipnir::sim
