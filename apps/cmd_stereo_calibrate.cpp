// `sleipnir stereo calibrate`: a two-camera rig from chessboard pairs, written as OpenCV YAML;
// with --mirror-box, the mirror box's two half-views from raw frames (each split and unmirrored
// by perception::unmirror_frame), written as a calibrated `rig: mirror_box` file.

#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include <opencv2/imgcodecs.hpp>

#include "sleipnir/perception/calibration.hpp"
#include "sleipnir/perception/mirror_box.hpp"

namespace sleipnir::apps {

void register_calibrate(CLI::App& stereo) {
  auto* cmd = stereo.add_subcommand("calibrate", "Calibrate and rectify a two-camera rig from chessboard pairs (leftNN / rightNN images)");
  static std::string dir, frames_dir, out;
  static perception::ChessboardOptions board;
  static bool json = false, mirror_box = false;
  auto* pairs_opt = cmd->add_option("--pairs", dir, "folder of left*.{jpg,png} and matching right* images");
  auto* mirror_opt = cmd->add_flag("--mirror-box", mirror_box, "calibrate the mirror box's half-views from raw frames (--frames)");
  auto* frames_opt = cmd->add_option("--frames", frames_dir, "with --mirror-box: folder of raw mirror-box frames (*.png, *.jpg)");
  frames_opt->needs(mirror_opt);
  mirror_opt->needs(frames_opt);
  pairs_opt->excludes(mirror_opt);

  cmd->add_option("--out", out, "write the rig as OpenCV YAML");
  auto* cols_opt = cmd->add_option("--cols", board.inner_cols, "inner corners along a board row");
  auto* rows_opt = cmd->add_option("--rows", board.inner_rows, "inner corners along a board column");
  auto* square_opt = cmd->add_option(
      "--square-m", board.square_m,
      "square size, m (default 0.025; with --mirror-box, a folder's boards.json from `render chessboards` gives the board)");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([cols_opt, rows_opt, square_opt] {
    if (!mirror_box && dir.empty()) throw CLI::RequiredError("--pairs (or --mirror-box --frames)");
    if (mirror_box) {
      if (!std::filesystem::is_directory(frames_dir)) throw core::InputError(frames_dir, "", "not a folder");
      // The board `render chessboards` drew, where the command line does not say.
      const auto boards_json = std::filesystem::path(frames_dir) / "boards.json";
      if (std::filesystem::exists(boards_json)) {
        std::ifstream in(boards_json);
        const auto j = nlohmann::json::parse(in, nullptr, false);
        const auto b = j.is_object() ? j.value("board", nlohmann::json()) : nlohmann::json();
        if (!b.is_object() || !b.value("cols", nlohmann::json()).is_number_integer() ||
            !b.value("rows", nlohmann::json()).is_number_integer() || !b.value("square_m", nlohmann::json()).is_number())
          throw core::InputError(boards_json.string(), "board", "expected {cols, rows, square_m}");
        if (!cols_opt->count()) board.inner_cols = b["cols"].get<int>();
        if (!rows_opt->count()) board.inner_rows = b["rows"].get<int>();
        if (!square_opt->count()) board.square_m = b["square_m"].get<double>();
      }
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(frames_dir)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      if (files.empty()) throw core::InputError(frames_dir, "", "no *.png or *.jpg frames in the folder");
      std::vector<perception::CalibrationView> views;
      for (const auto& f : files) {
        const cv::Mat frame = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
        if (frame.empty()) throw core::InputError(f.string(), "", "cannot read the image");
        if (!views.empty() && frame.size() != cv::Size(views[0].left.cols, views[0].left.rows * 2))
          throw core::InputError(f.string(), "", "frame size differs from " + views[0].left_source + "'s");
        const perception::MirrorViews v = perception::unmirror_frame(frame, f.string());
        views.push_back({v.upper, v.lower, f.string() + " (upper view)", f.string() + " (lower view)"});
      }
      perception::CalibrationReport rep;
      perception::MirrorBox box;
      box.calibration = perception::calibrate_stereo_views(views, board, rep, /*fix_k3=*/true);
      const auto& rig = *box.calibration;
      box.frame_width_px = views[0].left.cols;
      box.frame_height_px = views[0].left.rows * 2;
      box.fx_px = rig.left.fx_px();
      box.fy_px = rig.left.fy_px();
      box.cx_px = rig.left.cx_px();
      box.cy_px = rig.left.cy_px();
      box.baseline_m = rig.rectified.baseline_m;
      if (!rig.vertical() || !(rig.translation_m[1] < 0))
        throw core::InputError(frames_dir, "", "the calibration puts the lower view beside or above the upper one: not a mirror box's frames");
      if (!out.empty()) box.save(out);
      const cv::Vec<double, 5>& d = rig.left.distortion;
      nlohmann::json j{{"frames", rep.pairs_found},
                       {"skipped", rep.skipped},
                       {"upper_rms_px", rep.left_rms_px},
                       {"lower_rms_px", rep.right_rms_px},
                       {"stereo_rms_px", rep.stereo_rms_px},
                       {"upper_fx_px", rig.left.fx_px()},
                       {"upper_fy_px", rig.left.fy_px()},
                       {"upper_cx_px", rig.left.cx_px()},
                       {"upper_cy_px", rig.left.cy_px()},
                       {"upper_distortion", {d[0], d[1], d[2], d[3], d[4]}},
                       {"T_m", {rig.translation_m[0], rig.translation_m[1], rig.translation_m[2]}},
                       {"baseline_m", rig.rectified.baseline_m},
                       {"rectified_f_px", rig.rectified.fy_px}};
      if (json) {
        std::cout << j.dump() << "\n";
      } else {
        std::cout << fmt::format("{} of {} frames; RMS reprojection upper {:.3f} px, lower {:.3f} px, stereo {:.3f} px\n",
                                 rep.pairs_found, views.size(), rep.left_rms_px, rep.right_rms_px, rep.stereo_rms_px);
        std::cout << fmt::format("upper fx {:.2f} fy {:.2f} cx {:.2f} cy {:.2f} px, k1 {:.4f} k2 {:.4f}; baseline {:.4f} m; rectified f {:.2f} px\n",
                                 rig.left.fx_px(), rig.left.fy_px(), rig.left.cx_px(), rig.left.cy_px(), d[0], d[1],
                                 rig.rectified.baseline_m, rig.rectified.fy_px);
      }
      return;
    }
    std::vector<std::pair<std::string, std::string>> pairs;
    if (!std::filesystem::is_directory(dir)) throw core::InputError(dir, "", "not a folder");
    std::vector<std::filesystem::path> lefts;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().filename().string().rfind("left", 0) == 0) lefts.push_back(e.path());
    std::sort(lefts.begin(), lefts.end());
    for (const auto& l : lefts) {
      auto r = l.parent_path() / ("right" + l.filename().string().substr(4));
      if (std::filesystem::exists(r)) pairs.emplace_back(l.string(), r.string());
    }
    perception::CalibrationReport rep;
    const auto rig = perception::calibrate_stereo(pairs, board, rep);
    if (!out.empty()) rig.save(out);
    nlohmann::json j{{"pairs", rep.pairs_found},
                     {"left_rms_px", rep.left_rms_px},
                     {"right_rms_px", rep.right_rms_px},
                     {"stereo_rms_px", rep.stereo_rms_px},
                     {"left_fx_px", rig.left.fx_px()},
                     {"left_fy_px", rig.left.fy_px()},
                     {"left_cx_px", rig.left.cx_px()},
                     {"left_cy_px", rig.left.cy_px()},
                     {"baseline_m", rig.rectified.baseline_m},
                     {"rectified_f_px", rig.rectified.fx_px}};
    if (json) {
      std::cout << j.dump() << "\n";
    } else {
      std::cout << fmt::format("{} pairs; RMS reprojection left {:.3f} px, right {:.3f} px, stereo {:.3f} px\n",
                               rep.pairs_found, rep.left_rms_px, rep.right_rms_px, rep.stereo_rms_px);
      std::cout << fmt::format("left fx {:.2f} fy {:.2f} cx {:.2f} cy {:.2f} px; baseline {:.4f} m; rectified f {:.2f} px\n",
                               rig.left.fx_px(), rig.left.fy_px(), rig.left.cx_px(), rig.left.cy_px(),
                               rig.rectified.baseline_m, rig.rectified.fx_px);
    }
  });
}

}  // namespace sleipnir::apps
