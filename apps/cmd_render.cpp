// `sleipnir render`: one stereo frame of a scene from a vehicle pose, for people to look at.
// Writes the sensor frame, the rectified pair and a false-colour depth picture with each
// obstacle's image box, and prints one line per visible obstacle (or JSON with --json).
// `sleipnir render chessboards`: raw mirror-box frames of a chessboard held in poses a person
// calibrating would use, through the camera's optics (sim.camera.optics, or the flags), for
// `sleipnir stereo calibrate --mirror-box`.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "sleipnir/eval/sim_config.hpp"
#include "sleipnir/report/depth_plot.hpp"
#include "sleipnir/report/track_plot.hpp"
#include "sleipnir/sim/calibration_board.hpp"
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

struct ChessboardArgs {
  std::string config, out = "chessboards";
  int count = 15, seed = 1, supersample = 4;
  double scale = 1.0;
  perception::ChessboardOptions board{9, 6, 0.08};
  // Optics flags override the configuration's sim.camera.optics when given.
  std::vector<std::pair<std::string, double>> optics;
  bool json = false;
};

void run_chessboards(const ChessboardArgs& a) {
  const auto config = eval::sim_config(vehicle::load_config_file(a.config));
  sim::StereoCameraOptions cam = config.sim.camera;
  if (cam.layout != "mirror_box") throw core::InputError("sim.camera", "layout", "chessboard frames are for the mirror box");
  // As the site-visit trial scales the camera (camera_scale): even sizes, the focal length with them.
  cam.width_px = std::max(32, int(std::lround(cam.width_px * a.scale)) / 2 * 2);
  cam.height_px = std::max(32, int(std::lround(cam.height_px * a.scale)) / 2 * 2);
  cam.focal_px *= a.scale;
  auto& o = cam.optics;
  for (const auto& [key, value] : a.optics) {
    double* field = key == "k1" ? &o.k1 : key == "k2" ? &o.k2 : key == "p1" ? &o.p1 : key == "p2" ? &o.p2
                  : key == "upper_rx_deg" ? &o.upper_rx_deg : key == "upper_ry_deg" ? &o.upper_ry_deg
                  : key == "upper_rz_deg" ? &o.upper_rz_deg : key == "lower_rx_deg" ? &o.lower_rx_deg
                  : key == "lower_ry_deg" ? &o.lower_ry_deg : &o.lower_rz_deg;
    *field = value;
  }
  const sim::StereoRenderer check(cam);  // validates the optics (ranges, margin)
  const auto poses = sim::calibration_board_poses(cam, a.board, a.count, a.seed);
  const std::filesystem::path out(a.out);
  std::filesystem::create_directories(out);
  nlohmann::json j;
  j["frame_px"] = {cam.width_px, cam.height_px};
  j["focal_px"] = cam.focal_px;
  j["baseline_m"] = cam.baseline_m;
  j["optics"] = {{"k1", o.k1}, {"k2", o.k2}, {"p1", o.p1}, {"p2", o.p2},
                 {"upper_deg", {o.upper_rx_deg, o.upper_ry_deg, o.upper_rz_deg}},
                 {"lower_deg", {o.lower_rx_deg, o.lower_ry_deg, o.lower_rz_deg}}};
  j["board"] = {{"cols", a.board.inner_cols}, {"rows", a.board.inner_rows}, {"square_m", a.board.square_m}};
  j["frames"] = nlohmann::json::array();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const std::string name = fmt::format("board{:03d}.png", i);
    report::write_png((out / name).string(), sim::render_board_frame(cam, a.board, poses[i], a.supersample, a.seed + int(i)));
    const auto& p = poses[i];
    j["frames"].push_back({{"file", name},
                           {"R", {p.rotation(0, 0), p.rotation(0, 1), p.rotation(0, 2), p.rotation(1, 0), p.rotation(1, 1),
                                  p.rotation(1, 2), p.rotation(2, 0), p.rotation(2, 1), p.rotation(2, 2)}},
                           {"t_m", {p.translation_m[0], p.translation_m[1], p.translation_m[2]}}});
  }
  {
    std::ofstream f(out / "boards.json");
    f << j.dump(1) << "\n";
  }
  if (a.json) {
    std::cout << nlohmann::json{{"frames", poses.size()}, {"out", out.string()}, {"frame_px", j["frame_px"]}}.dump() << "\n";
    return;
  }
  std::cout << fmt::format("rendered {} chessboard frames ({} x {} px, f {:.1f} px) into {}/board*.png; poses, optics and the board in boards.json (stereo calibrate --mirror-box reads its board from it; {} m squares)\n",
                           poses.size(), cam.width_px, cam.height_px, cam.focal_px, out.string(), a.board.square_m);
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
  auto* boards = cmd->add_subcommand(
      "chessboards", "Render raw mirror-box frames of a chessboard in calibration poses, through the camera's optics");
  static ChessboardArgs cb;
  boards->add_option("--config", cb.config, "configuration file: sim.camera (default config/sleipnir.yaml)")->check(input_file());
  boards->add_option("--out", cb.out, "output folder (boardNNN.png, boards.json)")->capture_default_str();
  boards->add_option("--count", cb.count, "frames")->check(CLI::Range(1, 1000))->capture_default_str();
  boards->add_option("--seed", cb.seed, "selects the board poses and the noise")->check(CLI::Range(0, 2147483647));
  boards->add_option("--scale", cb.scale, "camera scale as the trial's camera_scale (0.5: 640 x 512)")
      ->check(CLI::Range(0.1, 1.0))->capture_default_str();
  boards->add_option("--supersample", cb.supersample, "rays per pixel along each axis (anti-aliasing)")
      ->check(CLI::Range(1, 16))->capture_default_str();
  boards->add_option("--cols", cb.board.inner_cols, "inner corners along a board row")->check(CLI::Range(3, 40))->capture_default_str();
  boards->add_option("--rows", cb.board.inner_rows, "inner corners along a board column")->check(CLI::Range(3, 40))->capture_default_str();
  boards->add_option("--square-m", cb.board.square_m, "square size, m")->check(CLI::Range(0.005, 1.0))->capture_default_str();
  for (const char* key : {"k1", "k2", "p1", "p2", "upper_rx_deg", "upper_ry_deg", "upper_rz_deg", "lower_rx_deg",
                          "lower_ry_deg", "lower_rz_deg"}) {
    std::string flag = std::string("--") + key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    boards->add_option_function<double>(flag, [k = std::string(key)](double v) { cb.optics.emplace_back(k, v); },
                                        std::string("sim.camera.optics.") + key + " (see `sleipnir config`)")
        ->check(finite_number());
  }
  boards->add_flag("--json", cb.json, "print one JSON object");
  boards->callback([] { run_chessboards(cb); });
  cmd->callback([cmd, boards] {
    if (cmd->got_subcommand(boards)) return;
    run(args);
  });
}

}  // namespace sleipnir::apps
