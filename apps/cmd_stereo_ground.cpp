// `sleipnir stereo ground`: the camera's mount on the vehicle (pitch, roll, height) from a frame of
// flat, clear ground, seen through the configured rig (perception.rig) and matched by the dense
// matcher; prints the perception.rig.mount block to put in the configuration. The chessboards
// calibrate the rig's views relative to each other; this calibrates the rig relative to the
// vehicle (perception/ground_plane.hpp).

#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "sleipnir/control/stereo_front_end.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/ground_plane.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/perception/stereo_matcher.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

namespace {
cv::Mat read_grey(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw core::InputError(path, "", "cannot read the image (missing, empty or not an image)");
  return m;
}
}  // namespace

void register_ground(CLI::App& stereo) {
  auto* cmd = stereo.add_subcommand(
      "ground", "Calibrate the camera's pitch, roll and height on the vehicle from a frame of flat, clear ground");
  static std::string frame, second, config = "config/sleipnir.yaml";
  static perception::GroundPlaneOptions ground;
  static bool json = false;
  cmd->add_option("--frame", frame, "the camera's frame (a raw mirror-box frame, or the left image of two cameras)")
      ->required();
  cmd->add_option("--second", second, "the right image, for a two-camera rig");
  cmd->add_option("--config", config, "configuration: perception.rig (the rig file and the mount to start from), "
                                      "perception.dense_stereo")
      ->capture_default_str();
  cmd->add_option("--min-range-m", ground.min_range_m, "ground nearer than this is left out")->capture_default_str();
  cmd->add_option("--max-range-m", ground.max_range_m, "ground farther than this is left out")->capture_default_str();
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
    const auto file = vehicle::load_config_file(config);
    const auto cfg = vehicle::vehicle_config(file);
    const auto rig = perception::RigInput::load(cfg.perception.rig);
    const cv::Mat image = read_grey(frame);
    const cv::Mat other_image = second.empty() ? cv::Mat() : read_grey(second);
    cv::Mat reference, other;
    rig.rectify(image, other_image, reference, other, frame);
    perception::StereoOptions matcher_options;
    matcher_options.dense = cfg.perception.dense_stereo;
    perception::StereoOutput out;
    perception::StereoMatcher::create(perception::StereoMethod::kDense, matcher_options)
        ->compute(reference, other, rig.geometry(), out);
    const auto upright = rig.transposed() ? control::untranspose(out.disparity) : out.disparity;
    const auto fit = perception::calibrate_mount_from_ground(upright, rig.mount(), ground, frame);
    const auto& was = rig.mount();
    const auto& m = fit.mount;
    if (json) {
      std::cout << nlohmann::json{{"frame", frame},
                                  {"points", fit.points},
                                  {"inliers", fit.inliers},
                                  {"rms_m", fit.rms_m},
                                  {"height_m", m.height_m},
                                  {"pitch_rad", m.pitch_rad},
                                  {"roll_rad", m.roll_rad},
                                  {"configured", {{"height_m", was.height_m}, {"pitch_rad", was.pitch_rad}, {"roll_rad", was.roll_rad}}}}
                       .dump()
                << "\n";
      return;
    }
    std::cout << fmt::format("ground plane: {} of {} points within {} m (RMS {:.3f} m)\n", fit.inliers, fit.points,
                             ground.inlier_distance_m, fit.rms_m);
    std::cout << fmt::format("camera height {:.3f} m (configured {:.3f}), pitch {:.4f} rad (configured {:.4f}), roll {:.4f} rad "
                             "(configured {:.4f}); yaw and position are not seen by a plane: kept\n",
                             m.height_m, was.height_m, m.pitch_rad, was.pitch_rad, m.roll_rad, was.roll_rad);
    std::cout << fmt::format("perception:\n  rig:\n    mount:\n      height_m: {:.4f}\n      pitch_rad: {:.5f}\n      roll_rad: {:.5f}\n",
                             m.height_m, m.pitch_rad, m.roll_rad);
  });
}

}  // namespace sleipnir::apps
