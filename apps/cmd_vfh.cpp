// `sleipnir vfh`: one range image to a heading and a speed (Marti, sections 4 and 5): the contour
// map against the rig's cutting-surface tables, the polar histogram straight from the image columns,
// VFH+ valleys, the chosen direction and speed; a picture like the paper's Fig. 9(c).

#include <cmath>
#include <iostream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/core/paths.hpp"
#include "sleipnir/core/units.hpp"
#include "sleipnir/navigation/heading_selector.hpp"
#include "sleipnir/navigation/image_histogram.hpp"
#include "sleipnir/navigation/vfh.hpp"
#include "sleipnir/navigation/vfh_speed.hpp"
#include "sleipnir/perception/contour_map.hpp"
#include "sleipnir/perception/contour_rig.hpp"
#include "sleipnir/perception/contour_scene.hpp"
#include "sleipnir/perception/cutting_surface.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"
#include "sleipnir/perception/image_file.hpp"
#include "sleipnir/report/track_plot.hpp"
#include "sleipnir/report/vfh_figure.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

namespace {

struct VfhArgs {
  std::string left_path, right_path, disparity_path, rig_path = "config/vfh_rig.yaml", config_path, viz_path, synthetic;
  double disparity_scale = 0.0;
  double target_deg = 0.0;
  double speed_mps = 2.0;
  double speed_limit_mps = 6.0;
  bool json = false;
};

perception::ContourScene synthetic_scene(const std::string& name) {
  perception::ContourScene s;
  if (name == "can") {
    s.cans.push_back({8.0, 0.8, 0.3, 1.0});
  } else if (name == "gap") {
    s.cans.push_back({8.0, 2.55, 0.3, 1.0});
    s.cans.push_back({8.0, -2.55, 0.3, 1.0});
    s.boxes.push_back({14.0, 14.5, -30.0, -3.5, 0.0, 1.5});
    s.boxes.push_back({14.0, 14.5, 3.0, 30.0, 0.0, 1.5});
  } else if (name == "wall") {
    s.boxes.push_back({6.0, 6.4, -40.0, 40.0, 0.0, 1.5});
  } else if (name != "open") {
    throw core::InputError("--synthetic", "", "unknown scene '" + name + "'; known: open, can, gap, wall");
  }
  return s;
}

}  // namespace

void register_vfh(CLI::App& app) {
  auto* cmd = app.add_subcommand("vfh", "One range image to a heading and speed: contour map, polar histogram, VFH+ valleys");
  static VfhArgs a;
  cmd->add_option("--disparity", a.disparity_path, "Disparity image (16-bit PNG value/256, 8-bit value/1, or float; 0 = unknown)");
  cmd->add_option("--left", a.left_path, "Instead of --disparity, a rectified pair: left image (with --right), matched by the dense stereo");
  cmd->add_option("--right", a.right_path, "Right image of the rectified pair");
  cmd->add_option("--synthetic", a.synthetic, "Instead of --disparity, a ray-cast scene: open, can, gap, wall");
  cmd->add_option("--rig", a.rig_path, "Rig YAML (section rig: stereo + mount)")->capture_default_str();
  cmd->add_option("--config", a.config_path, "Configuration (default config/sleipnir.yaml): sections navigation.vfh, navigation.vfh_image, perception.contour");
  cmd->add_option("--disparity-scale", a.disparity_scale, "Divide stored values by this (default 256 for 16-bit, 1 for 8-bit)")
      ->check(positive_number());
  cmd->add_option("--target-deg", a.target_deg, "Target direction, degrees left of straight ahead")
      ->capture_default_str()
      ->check(number_in(-180.0, 180.0));
  cmd->add_option("--speed", a.speed_mps, "Current speed, m/s (turning-radius mask)")->capture_default_str()->check(number_in(0.0, 100.0));
  cmd->add_option("--speed-limit", a.speed_limit_mps, "Speed profile's limit, m/s")->capture_default_str()->check(number_in(0.0, 100.0));
  cmd->add_flag("--json", a.json, "One JSON object");
  cmd->add_option("--viz", a.viz_path, "Write a picture like the paper's Fig. 9(c) (PNG)");
  cmd->callback([] {
    const int sources = int(!a.disparity_path.empty()) + int(!a.synthetic.empty()) + int(!a.left_path.empty());
    if (sources != 1 || a.left_path.empty() != a.right_path.empty()) {
      throw core::InputError("vfh", "", "give exactly one of --disparity, --synthetic or --left with --right");
    }
    const core::ConfigFile file = vehicle::load_config_file(a.config_path);  // config/sleipnir.yaml by default
    const auto cfg = vehicle::vehicle_config(file);
    const std::string rig_path = core::resolve_project_file(a.rig_path).string();
    const auto rig = perception::load_contour_rig(rig_path);
    // The rig's image is what every table below is sized by: refused before they are built.
    perception::check_image_pixels(rig.stereo.width_px, rig.stereo.height_px, cfg.limits.max_image_pixels, rig_path + ":rig.stereo");
    const auto& selector_opts = cfg.navigation.vfh;
    const auto& image_opts = cfg.navigation.vfh_image;
    const auto& contour_opts = cfg.perception.contour;
    const navigation::VfhOptions vo = image_opts.apply(selector_opts.vfh);
    vo.validate(file.source());

    perception::DisparityImage img;
    if (!a.synthetic.empty()) {
      img = perception::render_scene_disparity(synthetic_scene(a.synthetic), rig.stereo, rig.mount);
    } else if (!a.left_path.empty()) {
      const std::int64_t max_pixels = cfg.limits.max_image_pixels;
      const cv::Mat left = perception::read_image(a.left_path, cv::IMREAD_GRAYSCALE, max_pixels, "left image");
      const cv::Mat right = perception::read_image(a.right_path, cv::IMREAD_GRAYSCALE, max_pixels, "right image");
      for (const auto& [m, path] : {std::pair{&left, &a.left_path}, std::pair{&right, &a.right_path}}) {
        if (m->cols != rig.stereo.width_px || m->rows != rig.stereo.height_px) {
          throw core::InputError(*path, "", fmt::format("image is {}x{} but the rig is {}x{}", m->cols, m->rows,
                                                        rig.stereo.width_px, rig.stereo.height_px));
        }
      }
      perception::StereoOptions stereo;
      stereo.dense = cfg.perception.dense_stereo;
      perception::StereoOutput out;
      try {
        perception::StereoMatcher::create(perception::StereoMethod::kDense, stereo)->compute(left, right, rig.stereo, out);
      } catch (const cv::Exception& e) {
        throw core::InputError(a.left_path, "", "cannot match the pair: OpenCV: " + e.err);
      }
      img = std::move(out.disparity);
    } else {
      img.disparity = perception::read_disparity_image(a.disparity_path, a.disparity_scale, cfg.limits.max_image_pixels);
      if (img.disparity.cols != rig.stereo.width_px || img.disparity.rows != rig.stereo.height_px) {
        throw core::InputError(a.disparity_path, "", fmt::format("image is {}x{} but the rig is {}x{}", img.disparity.cols,
                                                                 img.disparity.rows, rig.stereo.width_px, rig.stereo.height_px));
      }
      img.geometry = rig.stereo;
    }
    const perception::CuttingSurfaceTables tables(rig.stereo, rig.mount, contour_opts);
    perception::ContourMap map;
    perception::classify_contours(img, tables, map);
    cv::Mat bands;
    perception::quantise_range(img, tables, bands);
    std::vector<navigation::PolarObstacle> obstacles;
    navigation::image_polar_obstacles(map, tables, obstacles);
    navigation::PolarHistogram h(vo.sectors);
    navigation::mark_field_of_view(tables, h);
    navigation::VfhPlus vfh(vo);
    const double target = core::deg_to_rad(a.target_deg);
    const auto r = vfh.step(obstacles, h, target, 0.0, a.speed_mps);

    const auto& so = selector_opts.speed;
    double speed = 0.0;
    std::string limit = "no valley";
    if (r.found) {
      const double profile = std::min(a.speed_limit_mps, so.max_speed_mps);
      const double clear = std::min(navigation::speed_for_obstacle_distance(r.obstacle_distance_m, so),
                                    navigation::speed_for_valley(r.valley_width_rad, vo.wide_valley_rad, so));
      const double turn = navigation::speed_for_turn(r.direction_rad, so);
      speed = std::max(0.0, std::min({profile, clear, turn}));
      limit = speed == profile ? "speed profile" : speed == clear ? "clearance" : "turn";
    }

    if (a.json) {
      nlohmann::json j;
      j["source"] = !a.synthetic.empty() ? "synthetic:" + a.synthetic : !a.left_path.empty() ? a.left_path : a.disparity_path;
      j["width_px"] = tables.width();
      j["height_px"] = tables.height();
      j["obstacle_cells"] = map.obstacle_cells;
      j["mode"] = r.found ? "vfh" : "stop";
      j["heading_deg"] = r.found ? nlohmann::json(core::rad_to_deg(r.direction_rad)) : nlohmann::json(nullptr);
      j["speed_mps"] = speed;
      j["speed_limited_by"] = limit;
      j["obstacle_distance_m"] = std::isfinite(r.obstacle_distance_m) ? nlohmann::json(r.obstacle_distance_m) : nlohmann::json(nullptr);
      j["valleys"] = nlohmann::json::array();
      for (const auto& v : r.valleys) {
        j["valleys"].push_back({{"right_deg", core::rad_to_deg(core::wrap_angle_rad(h.direction_of(v.start)))},
                                {"left_deg", core::rad_to_deg(core::wrap_angle_rad(h.direction_of(v.end(h.sectors()))))},
                                {"width_deg", core::rad_to_deg(v.width * h.sector_width_rad())}});
      }
      j["histogram"] = nlohmann::json::array();
      for (int k = 0; k < h.sectors(); ++k) {
        if (!h.known(k)) continue;
        j["histogram"].push_back({{"azimuth_deg", core::rad_to_deg(core::wrap_angle_rad(h.direction_of(k)))},
                                  {"value_px", h.value(k)},
                                  {"blocked", r.masked[std::size_t(k)] != 0}});
      }
      std::cout << j.dump() << "\n";
    } else {
      std::cout << fmt::format("range image: {}x{} px, {} obstacle cells\n", tables.width(), tables.height(), map.obstacle_cells);
      for (const auto& v : r.valleys) {
        std::cout << fmt::format("valley: {:+.1f} to {:+.1f} deg ({:.1f} deg wide)\n",
                                 core::rad_to_deg(core::wrap_angle_rad(h.direction_of(v.start))),
                                 core::rad_to_deg(core::wrap_angle_rad(h.direction_of(v.end(h.sectors())))),
                                 core::rad_to_deg(v.width * h.sector_width_rad()));
      }
      if (r.found) {
        std::cout << fmt::format("heading: {:+.1f} deg (left positive)\nspeed: {:.2f} m/s (set by {})\n",
                                 core::rad_to_deg(r.direction_rad), speed, limit);
      } else {
        std::cout << "heading: none, no valley in the polar histogram\nspeed: 0.00 m/s (stop)\n";
      }
    }
    if (!a.viz_path.empty()) {
      const cv::Mat pic = report::vfh_figure(map, bands, contour_opts.range_band_count, tables, h, r, vo, speed, so.max_speed_mps);
      report::write_png(a.viz_path, pic);
    }
    exit_code = r.found ? 0 : 3;
  });
}

}  // namespace sleipnir::apps
