// `sleipnir stereo calibrate`: a two-camera rig from chessboard pairs, written as OpenCV YAML.

#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/perception/calibration.hpp"

namespace sleipnir::apps {

void register_calibrate(CLI::App& stereo) {
  auto* cmd = stereo.add_subcommand("calibrate", "Calibrate and rectify a two-camera rig from chessboard pairs (leftNN / rightNN images)");
  static std::string dir, out;
  static perception::ChessboardOptions board;
  static bool json = false;
  cmd->add_option("--pairs", dir, "folder of left*.{jpg,png} and matching right* images")->required();
  cmd->add_option("--out", out, "write the rig as OpenCV YAML");
  cmd->add_option("--cols", board.inner_cols, "inner corners along a board row");
  cmd->add_option("--rows", board.inner_rows, "inner corners along a board column");
  cmd->add_option("--square-m", board.square_m, "square size, m");
  cmd->add_flag("--json", json, "print one JSON object");
  cmd->callback([] {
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
