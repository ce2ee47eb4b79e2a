// Test helpers for scenes that change under an approved plan (issue 25's watch and re-plan tests,
// on the simulated arm, over rosbridge and in the workbench): a generated cell written with a moved
// copy beside it, the distractor farthest from the reference plan's path (a bystander whose move
// must not stop the run), a perceived scene.json with one object shifted, the JSON lines of an
// execute run. Header-only: the tests that use it live in several folders.
#pragma once

#include "worldgen/cell.h"
#include "worldgen/writer.h"

#include <Eigen/Core>
#include <QString>
#include <QStringList>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace gw::test {

inline nlohmann::json readJsonFile(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

// The generated cell of task 1 at `seed` in DIR and, unless `object` is empty, the same cell with
// `object` moved by `by` (base frame) in DIR/changed, with its truth.
inline bool writeChangedCells(std::uint64_t seed, const std::string& object, const Eigen::Vector3d& by,
                              const std::string& dir) {
  worldgen::WorldgenOptions options;
  options.task = 1;
  options.seed = seed;
  if (!worldgen::writeWorkCell(options, dir)) return false;
  if (object.empty()) return true;
  auto moved = worldgen::cellWithObjectMoved(worldgen::makeWorkCell(options.task, options.seed), object, by);
  return moved && worldgen::writeCell(*moved, options, dir + "/changed");
}

// The reference plan's move_to positions in a cell's truth.json, in order.
inline std::vector<Eigen::Vector3d> referencePath(const nlohmann::json& truth) {
  std::vector<Eigen::Vector3d> path;
  for (const auto& step : truth["reference_plan"]["task_steps"]) {
    const std::string a = step.value("action", std::string());
    double x = 0, y = 0, z = 0;
    if (a.rfind("move_to([", 0) == 0 && std::sscanf(a.c_str(), "move_to([%lf, %lf, %lf])", &x, &y, &z) == 3)
      path.emplace_back(x, y, z);
  }
  return path;
}

// The distractor (neither the headphone nor its stand) farthest from the reference plan's
// straight-line path, and its distance; an empty name when the path or the distractors are missing.
inline std::pair<std::string, double> farBystander(const nlohmann::json& truth) {
  const std::vector<Eigen::Vector3d> path = referencePath(truth);
  std::string best;
  double farthest = 0;
  if (path.size() < 2) return {best, farthest};
  for (const auto& o : truth["objects"]) {
    const std::string name = o.value("name", std::string());
    if (name == "headphone" || name == "stand") continue;
    Eigen::Vector3d lo, hi;
    for (int a = 0; a < 3; ++a) lo[a] = o["extent"]["min"][a], hi[a] = o["extent"]["max"][a];
    double nearest = 1e9;
    for (size_t k = 0; k + 1 < path.size(); ++k)
      for (int s = 0; s <= 100; ++s) {
        const Eigen::Vector3d q = path[k] + (path[k + 1] - path[k]) * (s / 100.0);
        nearest = std::min(nearest, (q.cwiseMax(lo).cwiseMin(hi) - q).norm());
      }
    if (nearest > farthest) farthest = nearest, best = name;
  }
  return {best, farthest};
}

// A perceived scene.json with `name` moved by dx along the base frame's x (marker, candidates and
// extent); its mask points stay where they were, so they are dropped: judge by the extent.
inline nlohmann::json sceneWithObjectShifted(nlohmann::json scene, const std::string& name, double dx) {
  for (auto& o : scene["objects"]) {
    if (o["name"] != name) continue;
    o["marker_base"][0] = o["marker_base"][0].get<double>() + dx;
    for (auto& c : o["candidates"]) c["base"][0] = c["base"][0].get<double>() + dx;
    o["extent_base"]["min"][0] = o["extent_base"]["min"][0].get<double>() + dx;
    o["extent_base"]["max"][0] = o["extent_base"]["max"][0].get<double>() + dx;
  }
  scene.erase("object_points");
  return scene;
}

// The JSON objects among the lines an execute run printed.
inline std::vector<nlohmann::json> jsonLines(const QString& out) {
  std::vector<nlohmann::json> lines;
  for (const QString& line : out.split('\n', Qt::SkipEmptyParts)) {
    nlohmann::json j = nlohmann::json::parse(line.toStdString(), nullptr, false);
    if (j.is_object()) lines.push_back(std::move(j));
  }
  return lines;
}

}  // namespace gw::test
