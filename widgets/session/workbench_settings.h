// The workbench's settings: model backends, robot constraints, confidence weights, prompts
// folder, loop limits, the prompt image's format. Stored with QSettings; an API key never goes into that file: it is kept
// only when the operator ticks "remember the key", and then in the ApiKeyStore (the desktop
// keyring, else a file only the user can read); otherwise it comes from the environment.
#pragma once

#include "core/result.h"
#include "loop/loop.h"
#include "models/backend_factory.h"
#include "prompts/prompt_builder.h"
#include "session/api_key_store.h"

#include <QSettings>

#include <string>

namespace gw::ui {

struct WorkbenchSettings {
  models::BackendConfig vlm;                     // kind "offline" unless changed
  std::string supervisorKind = "none";   // "none" (the verifier alone) or a backend kind
  models::BackendConfig slm;
  bool rememberApiKey = false;
  // The limits the operator sets (safe zone, grip forces, clearance); the prompts state them
  // and the verifier checks them (verifierSettings() adds the arm's reach).
  plan::VerifierSettings limits;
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
  // Once operators' public keys exist (CONFIG/operators/*.pub), Send refuses an approval this
  // workbench could not sign (no key, or the key is not the operator's) unless this is set.
  bool allowUnsignedApprovals = false;
  // While a plan executes the live stream is perceived at this rate and compared with the
  // approved scene; a target that moved more than the tolerance stops the arm before its next step.
  double watchRateHz = 5;
  double watchToleranceM = 0.02;
  double rgbdDepthScale = 5000;
  std::string rgbdIntrinsics = "525,525,319.5,239.5";
  std::string imageFormat = "png";  // how the annotated image goes to the VLM: "png" or "jpeg"
  // Where the built-in segmenter looks for objects: "xmin,ymin,zmin,xmax,ymax,zmax" in the robot
  // base frame (metres); "" = the default (the arm's reach above the support plane when the
  // camera is calibrated, else everything the sensor sees).
  std::string workspace;

  // The verifier's limits follow the constraints the prompt states; the Panda's reach is checked.
  plan::VerifierSettings verifierSettings() const;
  std::string operatorOrLogin() const;
  loop::LoopSettings loopSettings() const;
  // Checks ranges and names; the message names the setting.
  Status validate() const;
};

// Reads what is stored over `defaults`; a missing or malformed value keeps its default. A
// remembered key comes from `keys` (none without it); a key an older version left in the
// settings file moves into `keys` and out of the file.
WorkbenchSettings loadSettings(QSettings& store, const WorkbenchSettings& defaults = {},
                               ApiKeyStore* keys = nullptr);
// Writes everything but the keys to `store`; a remembered key goes to `keys`, a key no longer
// remembered is removed from it. The error says where a key could not be kept.
Status saveSettings(QSettings& store, const WorkbenchSettings& settings, ApiKeyStore* keys = nullptr);
// The application's key store: service "Groundwork", the fallback folder "keys" beside `store`.
ApiKeyStore keyStoreBeside(const QSettings& store);

// The defaults shipped in resources/settings/defaults.json (compiled in), over the built-in ones.
WorkbenchSettings defaultSettings();
Result<WorkbenchSettings> settingsFromJson(const nlohmann::json& j, const WorkbenchSettings& base);

}  // namespace gw::ui
