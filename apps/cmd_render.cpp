// `sleipnir render`: one stereo frame of a scene from a vehicle pose, for people to look at.
// Writes the sensor frame, the rectified pair and a false-colour depth picture with each
// obstacle's image box, and prints one line per visible obstacle (or JSON with --json).

#include <filesystem>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "sleipnir/eval/sim_config.hpp"
#include "sleipnir/report/depth_plot.hpp"
#include "sleipnir/report/track_plot.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/sim/world_file.hpp"

namespace sleipnir::apps {

namespace {

struct RenderArgs {
  std::string scene, config, out = "render", layout;
  double east_m = 0.0, north_m = 0.0, yaw_rad = 0.0;
  int frame = 0;
  bool json = false;
};

// Two cans as in the paper's Table 2 photographs, with a rock, a box and a post beside the way.
sim::World default_world(const sim::WorldOptions& options) {
  return sim::World(options, {sim::trash_can(7.5, 0.9), sim::trash_can(16.5, -1.6), sim::rock(5.5, -2.2),
                         sim::box(11.0, 3.2, 0.8, 0.6, 0.6, 0.4), sim::post(22.0, 2.5)});
}

void run(const RenderArgs& a) {
  const auto config = eval::sim_config(vehicle::load_config_file(a.config));
  sim::StereoCameraOptions cam = config.sim.camera;
  if (!a.layout.empty()) cam.layout = a.layout;
  // A scene file brings its own world options; without one, the configuration's sim.world applies.
  const sim::World world =
      a.scene.empty() ? default_world(config.sim.world) : sim::load_world(a.scene);
  const sim::StereoRenderer renderer(cam);
  sim::VehiclePose pose;
  pose.east_m = a.east_m;
  pose.north_m = a.north_m;
  pose.yaw_rad = a.yaw_rad;
  const sim::StereoFrame f = renderer.render(world, pose, 0.0, std::uint64_t(a.frame));

  const std::filesystem::path out(a.out);
  std::filesystem::create_directories(out);
  if (renderer.mirror_box()) {
    report::write_png((out / "frame.png").string(), f.frame);
  } else {
    cv::Mat both;
    cv::hconcat(f.left, f.right, both);
    report::write_png((out / "frame.png").string(), both);
  }
  report::write_png((out / "left.png").string(), f.left);
  report::write_png((out / "right.png").string(), f.right);
  // Depth picture in the reference camera's upright view (the mirror box's transpose undone).
  const double max_d = renderer.geometry().disparity_px(2.0);
  cv::Mat depth = report::colour_disparity(f.truth.disparity, max_d);
  if (renderer.mirror_box()) cv::transpose(depth, depth);
  for (const auto& b : f.boxes) {
    cv::Rect r = b.box_px;
    if (renderer.mirror_box()) r = cv::Rect(r.y, r.x, r.height, r.width);
    cv::rectangle(depth, r, cv::Scalar(255, 255, 255), 2);
  }
  report::write_png((out / "depth.png").string(), depth);

  const auto& obs = world.obstacles();
  if (a.json) {
    nlohmann::json j;
    j["pose"] = {{"east_m", f.pose.east_m}, {"north_m", f.pose.north_m}, {"yaw_rad", f.pose.yaw_rad},
                 {"up_m", f.pose.up_m}, {"pitch_rad", f.pose.pitch_rad}, {"roll_rad", f.pose.roll_rad}};
    j["layout"] = cam.layout;
    j["files"] = {"frame.png", "left.png", "right.png", "depth.png"};
    j["boxes"] = nlohmann::json::array();
    for (const auto& b : f.boxes) {
      j["boxes"].push_back({{"obstacle", b.obstacle}, {"kind", sim::to_string(obs[b.obstacle].kind)},
                            {"box_px", {b.box_px.x, b.box_px.y, b.box_px.width, b.box_px.height}},
                            {"visible_px", b.visible_px}, {"range_m", b.range_m},
                            {"median_depth_m", b.median_depth_m}});
    }
    std::cout << j.dump() << "\n";
    return;
  }
  std::cout << "rendered " << cam.layout << " " << cam.width_px << "x" << cam.height_px << " into " << out.string()
            << "/{frame,left,right,depth}.png\n";
  for (const auto& b : f.boxes) {
    std::cout << sim::to_string(obs[b.obstacle].kind) << " #" << b.obstacle << ": range " << b.range_m
              << " m, median depth " << b.median_depth_m << " m, box " << b.box_px.x << "," << b.box_px.y << " "
              << b.box_px.width << "x" << b.box_px.height << " px (" << b.visible_px << " px visible)\n";
  }
}

}  // namespace

void register_render(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Render one stereo frame of a scene from a pose (PNG pictures and obstacle boxes)");
  static RenderArgs args;
  cmd->add_option("--scene", args.scene, "scene YAML (world options and obstacles); default: two cans, a rock, a box, a post")
      ->check(input_file());
  cmd->add_option("--config", args.config,
                  "configuration file: sim.camera, and sim.world without --scene (default config/sleipnir.yaml)")
      ->check(input_file());
  cmd->add_option("--east", args.east_m, "vehicle body origin, ENU east (m)")->check(finite_number());
  cmd->add_option("--north", args.north_m, "vehicle body origin, ENU north (m)")->check(finite_number());
  cmd->add_option("--yaw", args.yaw_rad, "vehicle heading, CCW from east (rad)")->check(finite_number());
  cmd->add_option("--frame", args.frame, "frame index (selects the sensor noise)")->check(number_in(0.0));
  cmd->add_option("--layout", args.layout, "override the camera layout")->check(CLI::IsMember({"mirror_box", "pair"}));
  cmd->add_option("--out", args.out, "output folder")->capture_default_str();
  cmd->add_flag("--json", args.json, "print one JSON object");
  cmd->callback([] { run(args); });
}

}  // namespace sleipnir::apps
