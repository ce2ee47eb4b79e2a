// The workbench's session file (File > Save session, the crash recovery file, and an archived
// session put in the same shape): JSON {groundwork_session: 1, inputs, frame, task,
// marker_corrections, object_names, plan, dialogue, calibration, recovery}, read here with every
// field checked, before anything of it is applied. What a session cannot do without (a known
// version, its inputs, a rigid calibration) is an error; a part that does not hold (a marker
// correction, an object's name, the plan, the recovery's stopped run) is left out with a warning
// that names it, and the rest is restored. docs/formats.md has the fields.
#pragma once

#include "core/result.h"
#include "plan/plan.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core/types.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace gw::document {

inline constexpr int kSessionVersion = 1;
inline constexpr std::uint64_t kMaxSessionBytes = 64ull << 20;

struct MarkerCorrection {
  std::size_t object = 0;  // index into the scene's objects (the workbench checks it is one)
  cv::Point px;            // the marker's new pixel, |x|, |y| <= 10^6
};

struct ObjectName {
  std::size_t object = 0;
  std::string name;
  bool fragile = false;
};

struct SessionCalibration {
  // Rigid (core/json_geometry.h's transformFromJson: finite, a rotation, last row 0 0 0 1).
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  std::string label = "calibrated";
};

// A run that stopped after `stepsDone` of its steps (the recovery file's stopped_run).
struct StoppedRun {
  nlohmann::json plan;  // the plan as sent (a plan planFromJson reads)
  std::size_t stepsDone = 0;  // 1 .. steps - 1
  std::string target;         // the arm it ran on
  bool ended = true;          // false: it was still running when the process ended
  bool replanUnderReview = false;
};

struct SessionFile {
  std::vector<std::string> inputs;  // at least one
  std::optional<int> frame;         // >= 0
  std::optional<std::string> task;
  std::vector<MarkerCorrection> corrections;
  std::vector<ObjectName> objectNames;
  std::optional<plan::Plan> plan;
  nlohmann::json dialogue;  // null when none; DialogueLog::applySessionJson reads it
  std::optional<SessionCalibration> calibration;
  std::optional<StoppedRun> stoppedRun;
  std::vector<std::string> warnings;  // each a part left out, and why
};

// `doc` read as a session; `origin` (a path, or "ARCHIVE, session N") names it in every message.
Result<SessionFile> sessionFromJson(const nlohmann::json& doc, const std::string& origin);
// The file at `path`: at most kMaxSessionBytes, nested at most 256 deep, then sessionFromJson.
Result<SessionFile> readSessionFile(const std::string& path);

}  // namespace gw::document
