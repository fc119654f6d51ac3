#include "sleipnir/eval/table2.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/report/depth_plot.hpp"

namespace sleipnir::eval {

namespace {

constexpr double kStars = -1.0;  // the paper's "***" in the table below

// Folsom 2007, Table 2: "Comparison of ground truth (true) and detected ranges (found) for two
// trash cans in each of 24 images (distances in meters)", as printed: image, true 1, found 1,
// true 2, found 2. The caption says 24 images; the table has 23 rows.
struct PaperRow {
  int image;
  double true1_m, found1_m, true2_m, found2_m;
};
constexpr PaperRow kPaperTable2[] = {
    {4, 9.4, 3.9, 9.8, 3.9},         {6, 3.4, 3.4, 7.5, 3.7},         {7, 3.4, 4.3, 7.3, 3.7},
    {8, 6.1, 3.3, 19.2, 29.7},       {9, 27.1, 100, 12.8, 17.5},      {10, 27.1, 100, 27.4, kStars},
    {11, 20.4, 100, 27.4, kStars},   {12, 20.4, 100, 20.4, 100},      {14, 13.4, 23.7, 16.5, 14.2},
    {15, 13.4, 35.3, 16.5, 14.7},    {16, 13.4, 27.1, 16.5, 14.9},    {17, 13.7, 28.1, 15.2, 26.2},
    {18, 13.7, 29.8, 13.7, 13.9},    {19, 13.7, 37.9, 13.7, 16.9},    {20, 13.7, 39.5, 3.7, 1.6},
    {22, 21.9, 76.6, 23.2, kStars},  {23, 29.3, kStars, 29.3, kStars}, {24, 29.3, kStars, 30.5, kStars},
    {25, 29.3, kStars, 45.7, 100},   {26, 32.0, 100, 45.7, 100},      {28, 39.6, kStars, 45.7, kStars},
    {29, 11.3, 11.4, 11.9, kStars},  {30, 10.1, 12.9, 11.9, 8.3},
};

std::optional<double> paper_value(double v) { return v == kStars ? std::nullopt : std::optional<double>(v); }

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json range_json(const BoxRange& r) {
  return r.status == BoxRangeStatus::kNone ? nlohmann::json(nullptr) : nlohmann::json(r.range_m);
}

const char* status_word(BoxRangeStatus s) {
  switch (s) {
    case BoxRangeStatus::kRange: return "range";
    case BoxRangeStatus::kNone: return "none";
    case BoxRangeStatus::kNonPositive: return "non_positive";
  }
  return "none";
}

sim::StereoCameraOptions scaled(sim::StereoCameraOptions cam, double scale) {
  cam.width_px = std::max(32, int(std::lround(cam.width_px * scale)) / 2 * 2);
  cam.height_px = std::max(32, int(std::lround(cam.height_px * scale)) / 2 * 2);
  cam.focal_px *= scale;
  return cam;
}

// Where the cans of one picture stand: footprint centres in ENU for the vehicle at the origin
// heading east, `forward_m` along the camera's optical axis (in plan) from the camera.
struct Placement {
  double cam_east_m = 0.0, cam_north_m = 0.0, axis_yaw_rad = 0.0;
  sim::Obstacle can_at(double forward_m, double lateral_m) const {
    const double c = std::cos(axis_yaw_rad), s = std::sin(axis_yaw_rad);
    return sim::trash_can(cam_east_m + forward_m * c - lateral_m * s, cam_north_m + forward_m * s + lateral_m * c);
  }
};

const sim::ObstacleImageBox* box_of(const sim::StereoFrame& f, int obstacle) {
  for (const auto& b : f.boxes) {
    if (b.obstacle == obstacle) return &b;
  }
  return nullptr;
}

}  // namespace

const std::vector<Table2Image>& folsom_table2() {
  static const std::vector<Table2Image> table = [] {
    std::vector<Table2Image> t;
    for (const auto& r : kPaperTable2) {
      t.push_back({r.image, {{r.true1_m, paper_value(r.found1_m)}, {r.true2_m, paper_value(r.found2_m)}}});
    }
    return t;
  }();
  return table;
}

std::vector<Table2Image> table2_custom(const std::vector<double>& ranges_m) {
  std::vector<Table2Image> out;
  for (std::size_t i = 0; i < ranges_m.size(); i += 2) {
    Table2Image im;
    for (std::size_t k = i; k < std::min(i + 2, ranges_m.size()); ++k) {
      if (!(ranges_m[k] > 0.5 && ranges_m[k] < 200.0)) {
        throw core::InputError("table2", "range " + std::to_string(k + 1),
                               fmt::format("{} m is not a range in (0.5, 200) m", ranges_m[k]));
      }
      im.cans.push_back({ranges_m[k], std::nullopt});
    }
    out.push_back(im);
  }
  return out;
}

std::vector<Table2Image> table2_select(const std::vector<int>& image_numbers) {
  std::vector<Table2Image> out;
  for (int n : image_numbers) {
    const auto& t = folsom_table2();
    if (std::none_of(t.begin(), t.end(), [n](const Table2Image& im) { return im.image == n; })) {
      std::string known;
      for (const auto& im : t) known += (known.empty() ? "" : ",") + std::to_string(im.image);
      throw core::InputError("table2", "image " + std::to_string(n), "the paper's Table 2 has no such image; it has " + known);
    }
  }
  for (const auto& im : folsom_table2()) {
    if (std::find(image_numbers.begin(), image_numbers.end(), im.image) != image_numbers.end()) out.push_back(im);
  }
  return out;
}

BoxRange median_range_in_box(const cv::Mat& disparity, const cv::Rect& box_px,
                             const perception::RectifiedStereo& geometry) {
  BoxRange r;
  if (disparity.empty() || disparity.type() != CV_32FC1) return r;
  const cv::Rect box = box_px & cv::Rect(0, 0, disparity.cols, disparity.rows);
  std::vector<float> d;
  d.reserve(std::size_t(std::max(0, box.area())));
  for (int v = box.y; v < box.y + box.height; ++v) {
    const float* row = disparity.ptr<float>(v);
    for (int u = box.x; u < box.x + box.width; ++u) {
      if (std::isfinite(row[u])) d.push_back(row[u]);
    }
  }
  r.valid_px = int(d.size());
  if (d.empty()) return r;
  const auto mid = d.begin() + std::ptrdiff_t(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  r.median_disparity_px = *mid;
  if (*mid <= 0.0f) {
    r.status = BoxRangeStatus::kNonPositive;
    r.range_m = kNonPositiveDisparityRange_m;
  } else {
    r.status = BoxRangeStatus::kRange;
    r.range_m = geometry.depth_m(*mid);
  }
  return r;
}

std::string to_table_text(const BoxRange& r) {
  switch (r.status) {
    case BoxRangeStatus::kRange: return fmt::format("{:.2f}", r.range_m);
    case BoxRangeStatus::kNonPositive: return fmt::format("{:.0f}", kNonPositiveDisparityRange_m);
    case BoxRangeStatus::kNone: return "***";
  }
  return "***";
}

const core::ParamTable<Table2Options>& Table2Options::params() {
  using O = Table2Options;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(camera_scale), "", 0.1, 1.0,
           "render sim.camera at this fraction of its resolution and focal length (1 = the full sensor)")
      .add(SLEIPNIR_PARAM(lateral_offset_m), "m", 0.0, 5.0,
           "can 1 stands this far left of the camera's optical axis, can 2 as far right")
      .add(SLEIPNIR_PARAM(place_by_depth),
           "move each can along the axis until the median true depth of its visible pixels is the true range")
      .add(SLEIPNIR_PARAM(search_margin), "", 0.0, 4.0,
           "widen the matcher's disparity search to this times the nearest can's disparity (0: as configured)")
      .add(SLEIPNIR_PARAM(frame_index), "", 0, 1000000, "selects the sensor noise of the rendered pictures");
  return t;
}

std::optional<double> Table2Measurement::error_pct() const {
  if (found.status == BoxRangeStatus::kNone) return std::nullopt;
  return 100.0 * (found.range_m - true_m) / true_m;
}

Table2Goal Table2Result::goal() const {
  Table2Goal g;
  for (const auto& c : cans) {
    if (c.true_m > 30.0 + 1e-9) continue;
    ++g.cans_upto_30m;
    const auto e = c.error_pct();
    if (!e || c.found.status != BoxRangeStatus::kRange) {
      ++g.missing_upto_30m;
      continue;
    }
    g.worst_pct_upto_30m = std::max(g.worst_pct_upto_30m, std::abs(*e));
    if (c.true_m <= 20.0 + 1e-9) g.worst_pct_upto_20m = std::max(g.worst_pct_upto_20m, std::abs(*e));
  }
  return g;
}

nlohmann::json Table2Result::to_json() const {
  nlohmann::json j;
  j["perception"] = perception;
  j["layout"] = layout;
  j["width_px"] = width_px;
  j["height_px"] = height_px;
  j["focal_px"] = geometry.fx_px;
  j["baseline_m"] = geometry.baseline_m;
  j["cans"] = nlohmann::json::array();
  for (const auto& c : cans) {
    j["cans"].push_back({{"image", c.image},
                         {"can", c.can},
                         {"true_m", c.true_m},
                         {"found_m", range_json(c.found)},
                         {"found_status", status_word(c.found.status)},
                         {"paper_found_m", optional_json(c.paper_found_m)},
                         {"truth_render_m", range_json(c.truth)},
                         {"error_pct", optional_json(c.error_pct())},
                         {"median_disparity_px", c.found.median_disparity_px},
                         {"valid_px", c.found.valid_px},
                         {"visible_px", c.visible_px},
                         {"lateral_m", c.lateral_m},
                         {"box_px", {c.box_px.x, c.box_px.y, c.box_px.width, c.box_px.height}}});
  }
  const auto g = goal();
  j["goal"] = {{"met", g.met()},
               {"worst_pct_upto_20m", g.worst_pct_upto_20m},
               {"worst_pct_upto_30m", g.worst_pct_upto_30m},
               {"missing_upto_30m", g.missing_upto_30m},
               {"cans_upto_30m", g.cans_upto_30m}};
  return j;
}

std::string Table2Result::markdown() const {
  std::string s = fmt::format(
      "Folsom 2007 Table 2 in simulation: {} {}x{}, f = {:.0f} px, B = {:.2f} m, perception {}\n\n"
      "| image | can | true (m) | paper found (m) | our found (m) | error | renderer truth (m) | valid px |\n"
      "|---:|---:|---:|---:|---:|---:|---:|---:|\n",
      layout, width_px, height_px, geometry.fx_px, geometry.baseline_m, perception);
  for (const auto& c : cans) {
    const auto e = c.error_pct();
    s += fmt::format("| {} | {} | {:.1f} | {} | {} | {} | {} | {} |\n", c.image, c.can, c.true_m,
                     c.paper_found_m ? fmt::format("{:.1f}", *c.paper_found_m) : std::string("***"),
                     to_table_text(c.found), e ? fmt::format("{:+.1f} %", *e) : std::string("-"),
                     to_table_text(c.truth), c.found.valid_px);
  }
  const auto g = goal();
  s += fmt::format(
      "\nGoal (within 5 % up to 20 m, within 10 % up to 30 m, none missing up to 30 m): {}; worst {:.1f} % up to 20 m, "
      "{:.1f} % up to 30 m, {} of {} missing up to 30 m\n",
      g.met() ? "met" : "MISSED", g.worst_pct_upto_20m, g.worst_pct_upto_30m, g.missing_upto_30m, g.cans_upto_30m);
  return s;
}

Table2Result run_table2(const std::vector<Table2Image>& images, const Table2Setup& setup,
                        const std::vector<int>& keep_images) {
  const Table2Options& o = setup.table2;
  Table2Options::params().validate(o, "table2", "sim.table2");
  const perception::StereoMethod method = perception::parse_stereo_method(
      setup.perception == "none" ? std::string("dense") : setup.perception, "table2:perception");
  perception::StereoMatcher::create(method, setup.stereo);  // refuses bad options before rendering

  const sim::StereoCameraOptions cam = scaled(setup.camera, o.camera_scale);
  const sim::StereoRenderer renderer(cam);
  // Placing the cans needs only their median true depth: a quick render at half the resolution.
  const sim::StereoRenderer placer(scaled(setup.camera, std::max(0.1, 0.5 * o.camera_scale)));
  const perception::RectifiedStereo g = renderer.geometry();

  Table2Result result;
  result.perception = perception::to_string(method);
  result.layout = cam.layout;
  result.width_px = cam.width_px;
  result.height_px = cam.height_px;
  result.geometry = g;

  // The vehicle at the origin heading east on the ground; the reference camera at its mount.
  const sim::World ground(setup.world);
  const sim::VehiclePose pose = ground.settle(0.0, 0.0, 0.0);
  Placement place;
  place.cam_east_m = pose.east_m + cam.mount.x_m * std::cos(pose.yaw_rad) - cam.mount.y_m * std::sin(pose.yaw_rad);
  place.cam_north_m = pose.north_m + cam.mount.x_m * std::sin(pose.yaw_rad) + cam.mount.y_m * std::cos(pose.yaw_rad);
  place.axis_yaw_rad = pose.yaw_rad + cam.mount.yaw_rad;
  const double cos_pitch = std::cos(cam.mount.pitch_rad);

  for (const auto& im : images) {
    const int n = int(im.cans.size());
    // Each picture its own sensor noise, the same whichever rows are run.
    const auto noise_key = std::uint64_t(o.frame_index) + std::uint64_t(std::max(0, im.image));
    std::vector<double> lateral(im.cans.size(), 0.0), forward(im.cans.size(), 0.0);
    for (int k = 0; k < n; ++k) {
      lateral[std::size_t(k)] = k == 0 ? o.lateral_offset_m : -o.lateral_offset_m;
      forward[std::size_t(k)] = im.cans[std::size_t(k)].true_m + sim::trash_can(0, 0).radius_m;
    }
    auto cans_at = [&] {
      std::vector<sim::Obstacle> cans;
      for (int k = 0; k < n; ++k) cans.push_back(place.can_at(forward[std::size_t(k)], lateral[std::size_t(k)]));
      return cans;
    };
    if (o.place_by_depth) {
      for (int iter = 0; iter < 4; ++iter) {
        const sim::World w(setup.world, cans_at());
        const sim::StereoFrame f = placer.render(w, pose, 0.0, noise_key);
        double worst_m = 0.0;
        for (int k = 0; k < n; ++k) {
          const auto* b = box_of(f, k);
          if (!b) continue;
          const double miss_m = im.cans[std::size_t(k)].true_m - b->median_depth_m;
          worst_m = std::max(worst_m, std::abs(miss_m));
          forward[std::size_t(k)] += miss_m / cos_pitch;  // depth grows with cos(pitch) per metre along the ground
        }
        if (worst_m < 0.002) break;
      }
    }
    const sim::World world(setup.world, cans_at());
    const sim::StereoFrame f = renderer.render(world, pose, 0.0, noise_key);

    // The matcher's search reaches the nearest can (with a margin), as a person would set it for the picture.
    double nearest_m = 1e9;
    for (const auto& c : im.cans) nearest_m = std::min(nearest_m, c.true_m);
    const double reach_px = o.search_margin > 0.0 ? o.search_margin * g.disparity_px(nearest_m) : 0.0;
    perception::StereoOptions so = setup.stereo;
    const int reach = int(std::ceil(reach_px));
    so.sparse.matching.max_disparity_px = std::max(so.sparse.matching.max_disparity_px, double(reach));
    so.dense.num_disparities = std::max(so.dense.num_disparities, reach - so.dense.min_disparity_px + 1);
    // The peers search the dense matcher's range (rounded up to 16s), widened alike.
    so.opencv.num_disparities = std::max(so.dense.min_disparity_px + so.dense.num_disparities, reach + 1);
    perception::StereoOutput matched;
    const auto matcher = perception::StereoMatcher::create(method, so);
    // The vehicle standing at the origin: the fovea of a matcher that takes one (the dense detail's).
    matcher->compute(f.left, f.right, g, matched,
                     perception::stereo_context(*matcher, g, renderer.mirror_box(), cam.mount, 0.0));
    const perception::DisparityImage& disparity = matched.disparity;
    // A coarser output (the dense detail's): each can's box is the whole output pixels inside it,
    // and the picture shows the disparity at the frame's resolution.
    const int binning = g.width_px / std::max(1, disparity.geometry.width_px);
    const auto box_in_output = [binning](const cv::Rect& b) {
      if (binning <= 1) return b;
      const int x0 = (b.x + binning - 1) / binning, y0 = (b.y + binning - 1) / binning;
      return cv::Rect(cv::Point(x0, y0), cv::Point(std::max(x0, b.br().x / binning), std::max(y0, b.br().y / binning)));
    };

    Table2Frame frame;
    frame.image = im.image;
    for (int k = 0; k < n; ++k) {
      Table2Measurement m;
      m.image = im.image;
      m.can = k + 1;
      m.true_m = im.cans[std::size_t(k)].true_m;
      m.paper_found_m = im.cans[std::size_t(k)].paper_found_m;
      m.lateral_m = lateral[std::size_t(k)];
      if (const auto* b = box_of(f, k)) {
        m.box_px = b->box_px;
        m.visible_px = b->visible_px;
        m.found = median_range_in_box(disparity.disparity, box_in_output(b->box_px), disparity.geometry);
        m.truth = median_range_in_box(f.truth.disparity, b->box_px, g);
      }
      result.cans.push_back(m);
      frame.cans.push_back(m);
    }
    if (std::find(keep_images.begin(), keep_images.end(), im.image) != keep_images.end()) {
      frame.left = f.left;
      frame.disparity = disparity;
      if (binning > 1) {  // nearest neighbour, in the frame's pixels
        cv::resize(disparity.disparity, frame.disparity.disparity, cv::Size(), binning, binning, cv::INTER_NEAREST);
        frame.disparity.disparity *= double(binning);
        frame.disparity.confidence.release();
        frame.disparity.geometry = g;
      }
      frame.truth = f.truth;
      result.frames.push_back(std::move(frame));
    }
  }
  return result;
}

std::vector<int> table2_picture_images(const std::vector<Table2Image>& images) {
  int nearest = -1, farthest = -1;
  double near_m = 1e9, far_m = -1.0;
  for (const auto& im : images) {
    for (const auto& c : im.cans) {
      if (c.true_m < near_m) near_m = c.true_m, nearest = im.image;
      if (c.true_m <= 30.0 && c.true_m > far_m) far_m = c.true_m, farthest = im.image;
    }
  }
  std::vector<int> out;
  if (nearest >= 0 || !images.empty()) out.push_back(nearest >= 0 ? nearest : images.front().image);
  if (farthest >= 0 && farthest != out.front()) out.push_back(farthest);
  return out;
}

cv::Mat table2_picture(const Table2Result& result, bool transposed) {
  std::vector<cv::Mat> rows;
  for (const auto& fr : result.frames) {
    // Colour scale per picture: red at 0.8 times the nearest can's range, so far cans stand out too.
    double nearest_m = 1e9;
    for (const auto& c : fr.cans) nearest_m = std::min(nearest_m, c.true_m);
    const double max_d = result.geometry.disparity_px(0.8 * nearest_m);
    cv::Mat grey = fr.left.clone(), disp = fr.disparity.disparity.clone();
    if (transposed) {
      cv::transpose(grey, grey);
      cv::transpose(disp, disp);
    }
    // Sparse points are single pixels: drawn as 5 x 5 squares (the nearer wins) so a person sees them.
    const cv::Mat known = disp == disp;  // false for NaN
    if (10 * std::size_t(cv::countNonZero(known)) < disp.total()) {
      cv::Mat filled = disp.clone();
      filled.setTo(-1.0f, ~known);
      cv::dilate(filled, filled, cv::Mat::ones(5, 5, CV_8U));
      filled.setTo(perception::DisparityImage::unknown(), filled < 0.0f);
      disp = filled;
    }
    cv::Mat view;
    cv::cvtColor(grey, view, cv::COLOR_GRAY2BGR);
    cv::Mat depth = report::colour_disparity(disp, max_d);
    const double font = std::max(0.4, view.cols / 1600.0);
    const int thick = std::max(1, int(std::lround(font * 2.0)));
    for (const auto& c : fr.cans) {
      if (c.box_px.empty()) continue;
      cv::Rect r = c.box_px;
      if (transposed) r = cv::Rect(r.y, r.x, r.height, r.width);
      const std::string label = fmt::format("{}: true {:.1f} m, found {}", c.can, c.true_m, to_table_text(c.found));
      // Can 1's label above its box, can 2's below, so two cans side by side do not overwrite each other.
      const int x = std::clamp(r.x - r.width, 0, std::max(0, view.cols - int(380 * font)));
      const cv::Point at(x, c.can == 1 ? std::max(int(20 * font), r.y - int(8 * font))
                                       : std::min(view.rows - 4, r.y + r.height + int(26 * font)));
      cv::rectangle(view, r, cv::Scalar(0, 255, 0), thick);
      cv::putText(view, label, at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 255, 0), thick);
      cv::rectangle(depth, r, cv::Scalar(255, 255, 255), thick);
      cv::putText(depth, label, at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), thick);
    }
    cv::Mat row;
    cv::hconcat(view, depth, row);
    cv::Mat title(int(40 * font) + 10, row.cols, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(title,
                fmt::format("Table 2 image {}: reference view (left), {} disparity (right; red {:.1f} m or nearer, "
                            "blue far, black unknown)",
                            fr.image, result.perception, 0.8 * nearest_m),
                cv::Point(10, int(30 * font)), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), thick);
    cv::vconcat(title, row, row);
    rows.push_back(row);
  }
  if (rows.empty()) return {};
  cv::Mat out;
  cv::vconcat(rows, out);
  return out;
}

}  // namespace sleipnir::eval
