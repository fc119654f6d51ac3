// `sleipnir sim table2`: the paper's Table 2 (Folsom 2007, sec. III) in simulation. Renders two
// trash cans per picture at each true range of the table with the configured camera, runs the
// configured perception, and prints per can our found range (median inside the can's image box)
// beside the paper's found range and the truth, as Markdown (or JSON with --json). With --out,
// writes table2.md, table2.json and table2.png there.

#include <filesystem>
#include <fstream>
#include <iostream>

#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/eval/sim_config.hpp"
#include "sleipnir/eval/table2.hpp"
#include "sleipnir/report/track_plot.hpp"

namespace sleipnir::apps {

namespace {

struct Table2Args {
  std::string config, out, perception;
  std::vector<double> ranges_m;
  std::vector<int> images;
  double camera_scale = -1.0;  // < 0: the configuration's
  bool json = false;
};

void run_table2_command(const Table2Args& a) {
  const auto cfg = eval::sim_config(vehicle::load_config_file(a.config));
  eval::Table2Setup setup;
  setup.camera = cfg.sim.camera;
  setup.world = cfg.sim.world;
  setup.perception = a.perception.empty() ? control::to_string(cfg.vehicle.control.autopilot.perception) : a.perception;
  if (setup.perception == "none") setup.perception = "dense";
  setup.stereo = cfg.vehicle.autopilot().stereo;
  setup.table2 = cfg.sim.table2;
  if (a.camera_scale > 0.0) setup.table2.camera_scale = a.camera_scale;

  if (!a.ranges_m.empty() && !a.images.empty()) {
    throw core::InputError("sim table2", "--ranges", "give either --ranges or --images, not both");
  }
  const auto images = !a.ranges_m.empty() ? eval::table2_custom(a.ranges_m)
                      : !a.images.empty() ? eval::table2_select(a.images)
                                          : eval::folsom_table2();
  const auto keep = a.out.empty() ? std::vector<int>{} : eval::table2_picture_images(images);
  const eval::Table2Result r = eval::run_table2(images, setup, keep);

  const std::string md = r.markdown();
  const nlohmann::json j = r.to_json();
  if (!a.out.empty()) {
    const std::filesystem::path out(a.out);
    std::filesystem::create_directories(out);
    core::write_text(out / "table2.md", md);
    core::write_text(out / "table2.json", j.dump(2) + "\n");
    const cv::Mat picture = eval::table2_picture(r, setup.camera.layout == "mirror_box");
    if (!picture.empty()) report::write_png((out / "table2.png").string(), picture);  // a failed write: exit 1
  }
  std::cout << (a.json ? j.dump() + "\n" : md);
  exit_code = 0;
}

}  // namespace

void register_sim_table2(CLI::App& sim) {
  static Table2Args args;
  auto* cmd = sim.add_subcommand("table2", "The paper's Table 2: two trash cans per picture at its true ranges, found vs true");
  cmd->add_option("--config", args.config,
                  "configuration file: sim.camera, sim.world, control.autopilot.perception, perception.*, sim.table2 "
                  "(default config/sleipnir.yaml)")
      ->check(input_file());
  cmd->add_option("--out", args.out, "write table2.md, table2.json and table2.png into this folder");
  cmd->add_option("--ranges", args.ranges_m, "custom true ranges (m), two cans per picture, instead of the paper's rows")
      ->delimiter(',');
  cmd->add_option("--images", args.images, "only the paper's rows with these image numbers (e.g. 6,29)")->delimiter(',');
  cmd->add_option("--perception", args.perception,
                  "stereo matcher (default: control.autopilot.perception; none = dense; bm, sgbm = OpenCV StereoBM, StereoSGBM, the peers)")
      ->check(CLI::IsMember({"dense", "sparse", "bm", "sgbm", "none"}));
  cmd->add_option("--camera-scale", args.camera_scale, "render at this fraction of sim.camera (default sim.table2.camera_scale)")
      ->check(number_in(0.1, 1.0));
  cmd->add_flag("--json", args.json, "print one JSON object instead of the Markdown table");
  cmd->callback([] { run_table2_command(args); });
}

}  // namespace sleipnir::apps
