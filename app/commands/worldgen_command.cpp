// `groundwork worldgen`: a synthetic work cell for one of the paper's four tasks, rendered by the
// CPU ray caster into an ordinary scene input (DIR/scene.json and its files) plus DIR/truth.json;
// --change also writes the cell with one object moved (DIR/changed/), for scenes that change.
#include "commands/cli.h"
#include "core/json_limits.h"
#include "commands/commands.h"
#include "core/numbers.h"
#include "worldgen/board_scene.h"
#include "worldgen/writer.h"

#include <QCommandLineParser>

#include <cstdio>
#include <algorithm>
#include <optional>
#include <utility>

namespace gw::app {

int runWorldgen(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({
      {"task", "The paper's task: 1 hang the headphone on the stand, 2 take it off the stand and "
               "place it, 3 move the stand then hang it, 4 'I want to listen to music'.", "1|2|3|4"},
      {"seed", "Seed of the poses, distractors, phrasing and noise (default 1): the same seed, the "
               "same bytes.", "S", "1"},
      {"noise", "Depth noise: none (default, exact depth) or kinect.", "none|kinect", "none"},
      {"lidar", "Also write a spinning LiDAR scan (DIR/lidar.bin, DIR/scene_lidar.json)."},
      {"lidar-beams", "LiDAR beams (default 64).", "N", "64"},
      {"lidar-columns", "LiDAR azimuth steps over 360 degrees (default 2000).", "N", "2000"},
      {"board", "Also a ChArUco board on the table at an exactly known pose: DIR/board.png, "
                "DIR/intrinsics.json, DIR/board_to_base.json, DIR/board_truth.json.",
       "charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT"},
      {"hand-eye-views", "With --board: also N views of the board from a camera on the arm's wrist, "
                         "DIR/hand_eye/ (view<i>.png, poses.json for calibrate --hand-eye, truth.json).", "N"},
      {"change", "Also DIR/changed/: the same cell with OBJECT moved by DX, DY[, DZ] metres in the "
                 "base frame, rendered, with its truth (the goal kept; no reference plan: it was made "
                 "for the cell before the move).", "OBJECT:DX,DY[,DZ]"},
      {"depth-dropout", "With --lidar: the depth image has no depth on OBJECT (black or shiny to a "
                        "structured-light camera); DIR/scene_fused.json fuses the scan into the RGB-D "
                        "pair.", "OBJECT"},
      {"out", "Output folder.", "DIR"},
  });
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Writes a synthetic work cell with exact ground truth: DIR/scene.json "
                              "(rgb.png, depth.png, labels.png), DIR/truth.json."))
    return *code;
  if (!p.isSet("task")) return usage("--task is required");
  if (!p.isSet("out")) return usage("--out is required");
  worldgen::WorldgenOptions options;
  auto task = parseInteger(opt(p, "task"));
  if (!task || *task < 1 || *task > 4) return usage("--task: 1, 2, 3 or 4, not '" + opt(p, "task") + "'");
  options.task = static_cast<int>(*task);
  auto seed = parseInteger(opt(p, "seed"));
  if (!seed || *seed < 0) return usage("--seed: a whole number of at least 0, not '" + opt(p, "seed") + "'");
  options.seed = static_cast<std::uint64_t>(*seed);
  const std::string noise = opt(p, "noise");
  if (noise != "none" && noise != "kinect") return usage("--noise: none or kinect, not '" + noise + "'");
  options.kinectNoise = noise == "kinect";
  options.lidar = p.isSet("lidar");
  auto beams = parseInteger(opt(p, "lidar-beams"));
  auto columns = parseInteger(opt(p, "lidar-columns"));
  if (!beams || *beams < 1 || *beams > 512) return usage("--lidar-beams: a whole number in [1, 512]");
  if (!columns || *columns < 1 || *columns > 20000) return usage("--lidar-columns: a whole number in [1, 20000]");
  options.lidarSpec.beams = static_cast<int>(*beams);
  options.lidarSpec.columns = static_cast<int>(*columns);
  if (p.isSet("depth-dropout")) {
    if (!options.lidar) return usage("--depth-dropout needs --lidar (the scan is what sees the object)");
    options.depthDropout = p.value("depth-dropout").toStdString();
    if (options.depthDropout.empty()) return usage("--depth-dropout: the object name is empty");
    const worldgen::WorkCell cell = worldgen::makeWorkCell(options.task, options.seed);
    if (cell.find(options.depthDropout) < 0) {
      std::string names;
      for (const auto& o : cell.objects) names += (names.empty() ? "" : ", ") + o.name;
      return usage("--depth-dropout: no object named '" + options.depthDropout + "' in the cell (it has " + names + ")");
    }
  }
  std::optional<calibration::BoardSpec> board;
  if (p.isSet("board")) {
    auto spec = calibration::parseBoardSpec(opt(p, "board"));
    if (!spec) return usage("--board: " + spec.error());
    board = *spec;
  }
  int handEyeViews = 0;
  if (p.isSet("hand-eye-views")) {
    auto n = parseInteger(opt(p, "hand-eye-views"));
    if (!n || *n < 3 || *n > 100) return usage("--hand-eye-views: a whole number in [3, 100]");
    if (!board) return usage("--hand-eye-views needs --board");
    handEyeViews = static_cast<int>(*n);
  }
  std::optional<std::pair<std::string, Eigen::Vector3d>> change;
  if (p.isSet("change")) {
    const std::string text = opt(p, "change");
    const auto colon = text.find(':');
    if (colon == std::string::npos || colon == 0) return usage("--change: OBJECT:DX,DY[,DZ], not '" + text + "'");
    Eigen::Vector3d by = Eigen::Vector3d::Zero();
    const std::string numbers = text.substr(colon + 1);
    size_t start = 0;
    int n = 0;
    for (; start <= numbers.size() && n < 4; ++n) {
      const size_t comma = std::min(numbers.find(',', start), numbers.size());
      auto v = numberOption(numbers.substr(start, comma - start), "change", -10, 10);
      if (!v) return usage(v.error() + " (OBJECT:DX,DY[,DZ] in metres)");
      if (n < 3) by[n] = *v;
      start = comma + 1;
    }
    if (n < 2 || n > 3) return usage("--change: two or three offsets in metres after OBJECT:, not '" + numbers + "'");
    change = std::make_pair(text.substr(0, colon), by);
  }
  const std::string dir = opt(p, "out");
  if (auto st = worldgen::writeWorkCell(options, dir); !st) return fail(st.error());
  if (change) {
    auto moved = worldgen::cellWithObjectMoved(worldgen::makeWorkCell(options.task, options.seed), change->first,
                                               change->second);
    if (!moved) return usage("--change: " + moved.error());
    if (auto st = worldgen::writeCell(*moved, options, dir + "/changed"); !st) return fail(st.error());
  }
  if (handEyeViews > 0)
    if (auto st = worldgen::writeHandEyeViews(worldgen::makeWorkCell(options.task, options.seed), *board, handEyeViews,
                                              dir + "/hand_eye");
        !st)
      return fail(st.error());
  if (board)
    if (auto st = worldgen::writeBoardCell(worldgen::makeWorkCell(options.task, options.seed), *board, dir); !st)
      return fail(st.error());
  nlohmann::json summary = {{"scene", dir + "/scene.json"}, {"truth", dir + "/truth.json"},
                            {"lidar_scene", options.lidar ? nlohmann::json(dir + "/scene_lidar.json") : nlohmann::json()},
                            {"fused_scene", options.lidar ? nlohmann::json(dir + "/scene_fused.json") : nlohmann::json()}};
  if (board)
    summary["board"] = {{"image", dir + "/board.png"}, {"intrinsics", dir + "/intrinsics.json"},
                        {"board_to_base", dir + "/board_to_base.json"}, {"truth", dir + "/board_truth.json"}};
  if (change)
    summary["changed"] = {{"scene", dir + "/changed/scene.json"}, {"truth", dir + "/changed/truth.json"},
                          {"object", change->first},
                          {"by_m", {change->second.x(), change->second.y(), change->second.z()}}};
  if (handEyeViews > 0) summary["hand_eye"] = {{"poses", dir + "/hand_eye/poses.json"}, {"views", handEyeViews}};
  std::printf("%s\n", dumpLenient(summary).c_str());
  return 0;
}

}  // namespace gw::app
