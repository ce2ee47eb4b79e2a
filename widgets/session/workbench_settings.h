// The workbench's settings: model backends, robot constraints, confidence weights, prompts
// folder, loop limits. Stored with QSettings; an API key is never written unless the operator
// ticks "remember the key" (otherwise it comes from the environment, as the backends read it).
#pragma once

#include "core/result.h"
#include "loop/loop.h"
#include "models/backend_factory.h"
#include "prompts/prompt_builder.h"

#include <QSettings>

#include <string>

namespace gw::ui {

struct WorkbenchSettings {
  BackendConfig vlm;                     // kind "offline" unless changed
  std::string supervisorKind = "none";   // "none" (the verifier alone) or a backend kind
  BackendConfig slm;
  bool rememberApiKey = false;
  RobotConstraints constraints;
  std::string weights = "default";  // a preset name or "l1,l2,l3,l4"
  std::string promptsFolder;        // "" = the standard search path
  std::string strategy = "direct";
  int maxIterations = 5;
  double tau = 0.8;
  std::string archivePath;   // "" = no archive
  std::string outboxFolder;  // where Send records each sent plan and its approval; "" = user data
  std::string robotTarget = "sim";  // "sim" (the simulated arm) or "rosbridge"
  std::string rosbridgeUrl = "ws://127.0.0.1:9090";
  std::string rosPlanTopic = "/groundwork/plan";
  std::string rosStatusTopic = "/groundwork/status";
  std::string rosStopTopic = "/groundwork/stop";
  std::string rosTargetsTopic = "/groundwork/targets";
  std::string rosStartService = "/groundwork/start";
  std::string rosStopService = "/groundwork/stop_execution";
  std::string operatorName;  // recorded with every approval; "" = the login name
  double rgbdDepthScale = 5000;
  std::string rgbdIntrinsics = "525,525,319.5,239.5";

  // The verifier's limits follow the constraints the prompt states; the Panda's reach is checked.
  plan::VerifierSettings verifierSettings() const;
  std::string operatorOrLogin() const;
  loop::LoopSettings loopSettings() const;
  // Checks ranges and names; the message names the setting.
  Status validate() const;
};

// Reads what is stored over `defaults`; a missing or malformed value keeps its default.
WorkbenchSettings loadSettings(QSettings& store, const WorkbenchSettings& defaults = {});
void saveSettings(QSettings& store, const WorkbenchSettings& settings);

// The defaults shipped in resources/settings/defaults.json (compiled in), over the built-in ones.
WorkbenchSettings defaultSettings();
Result<WorkbenchSettings> settingsFromJson(const nlohmann::json& j, const WorkbenchSettings& base);

}  // namespace gw::ui
