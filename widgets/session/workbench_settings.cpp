#include "session/workbench_settings.h"
#include "core/qstring.h"
#include "core/json_limits.h"

#include "confidence/confidence.h"
#include "document/prompt_image.h"
#include "document/scene_watch.h"
#include "robot/arm_model.h"
#include "segmentation/segmentation.h"
#include "session/resources.h"

#include <QFile>
#include <QFileInfo>

#include <cmath>

namespace gw::ui {
namespace {

bool knownKind(const std::string& k) { return k == "offline" || k == "openai" || k == "ollama"; }

std::string readString(QSettings& s, const char* key, const std::string& fallback) {
  const QVariant v = s.value(key);
  return v.isValid() && v.canConvert<QString>() ? v.toString().left(4096).toStdString() : fallback;
}

double readNumber(QSettings& s, const char* key, double fallback) {
  bool ok = false;
  const double v = s.value(key).toDouble(&ok);
  return ok && std::isfinite(v) ? v : fallback;
}

void readBackend(QSettings& s, const char* group, models::BackendConfig& c) {
  s.beginGroup(group);
  c.kind = readString(s, "kind", c.kind);
  c.baseUrl = readString(s, "base_url", c.baseUrl);
  c.model = readString(s, "model", c.model);
  c.timeoutS = readNumber(s, "timeout_s", c.timeoutS);
  s.endGroup();
}

void writeBackend(QSettings& s, const char* group, const models::BackendConfig& c) {
  s.beginGroup(group);
  s.setValue("kind", qs(c.kind));
  s.setValue("base_url", qs(c.baseUrl));
  s.setValue("model", qs(c.model));
  s.setValue("timeout_s", c.timeoutS);
  s.remove("api_key");  // older versions kept a remembered key here
  s.endGroup();
}

// The key of one backend ("vlm", "slm"): from the key store, or moved there from the settings
// file, where versions before the key store kept it.
std::string readKey(QSettings& s, const char* account, ApiKeyStore* keys, const std::string& fallback) {
  const std::string legacyKey = std::string(account) + "/api_key";
  const std::string legacy = readString(s, legacyKey.c_str(), "");
  if (!keys) return legacy.empty() ? fallback : legacy;
  if (!legacy.empty() && keys->save(account, legacy)) {
    s.remove(QString::fromStdString(legacyKey));
    return legacy;
  }
  auto stored = keys->load(account);
  return stored && *stored ? **stored : fallback;
}

Result<Eigen::Vector3d> vec3(const nlohmann::json& j, const std::string& key) {
  if (!j.is_array() || j.size() != 3) return makeError(key + ": expected [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<std::size_t>(i)].is_number()) return makeError(key + ": expected numbers");
    v[i] = j[static_cast<std::size_t>(i)].get<double>();
  }
  return v;
}

}  // namespace

plan::VerifierSettings WorkbenchSettings::verifierSettings() const {
  plan::VerifierSettings v = limits;
  static const auto panda = std::make_shared<robot::ArmModel>(robot::ArmModel::panda());
  v.reachable = robot::reachabilityCheck(panda);
  return v;
}

std::string WorkbenchSettings::operatorOrLogin() const {
  if (!operatorName.empty()) return operatorName;
  const QString login = qEnvironmentVariable("USER", qEnvironmentVariable("USERNAME"));
  return login.isEmpty() ? std::string("operator") : login.toStdString();
}

loop::LoopSettings WorkbenchSettings::loopSettings() const {
  loop::LoopSettings s;
  s.maxIterations = maxIterations;
  s.tau = tau;
  s.strategy = strategy;
  s.verifier = verifierSettings();
  return s;
}

Status WorkbenchSettings::validate() const {
  if (!knownKind(vlm.kind)) return makeError("model backend: expected offline, openai or ollama, got '" + vlm.kind + "'");
  if (supervisorKind != "none" && !knownKind(supervisorKind))
    return makeError("supervisor: expected none, openai or ollama, got '" + supervisorKind + "'");
  if (supervisorKind == "offline") return makeError("supervisor: the offline planner cannot supervise");
  const plan::VerifierSettings& c = limits;
  if (!(c.maxForceN > 0 && c.maxForceN <= 1000)) return makeError("max grip force: expected 0 < F <= 1000 N");
  if (!(c.fragileForceN > 0 && c.fragileForceN <= c.maxForceN))
    return makeError("fragile grip force: expected 0 < F <= the max grip force");
  if (!(c.obstacleClearance >= 0 && c.obstacleClearance <= 2)) return makeError("clearance: expected 0 to 2 m");
  for (int a = 0; a < 3; ++a)
    if (!(c.safeZone.min[a] < c.safeZone.max[a])) return makeError("safe zone: min must be below max on every axis");
  if (auto w = confidence::parseWeights(weights); !w) return makeError("confidence weights: " + w.error());
  if (!prompts::isVlmStrategy(strategy)) return makeError("strategy: expected " + prompts::vlmStrategyList());
  if (maxIterations < 1 || maxIterations > 50) return makeError("iterations: expected 1 to 50");
  if (!(tau > 0 && tau < 1)) return makeError("acceptance confidence: expected 0 < tau < 1");
  if (!(rgbdDepthScale > 0)) return makeError("RGB-D depth scale: expected a positive number");
  if (auto f = document::parseImageFormat(imageFormat); !f) return Error{f.error()};
  if (!workspace.empty())
    if (auto box = segmentation::parseWorkspace(workspace); !box) return Error{box.error()};
  document::SceneWatchSettings watch;
  watch.rateHz = watchRateHz;
  watch.moveToleranceM = watchToleranceM;
  if (const std::string why = document::sceneWatchSettingsProblem(watch); !why.empty()) return makeError(why);
  if (robotTarget != "sim" && robotTarget != "rosbridge")
    return makeError("robot target: expected sim or rosbridge, got '" + robotTarget + "'");
  if (robotTarget == "rosbridge" && rosbridgeUrl.rfind("ws://", 0) != 0 && rosbridgeUrl.rfind("wss://", 0) != 0)
    return makeError("rosbridge URL: expected ws://HOST:PORT, got '" + rosbridgeUrl + "'");
  for (const std::string* topic : {&rosPlanTopic, &rosStatusTopic, &rosStopTopic, &rosTargetsTopic,
                                   &rosStartService, &rosStopService})
    if (topic->empty() || (*topic)[0] != '/')
      return makeError("rosbridge topic or service: expected a name starting with '/', got '" + *topic + "'");
  return {};
}

WorkbenchSettings loadSettings(QSettings& s, const WorkbenchSettings& defaults, ApiKeyStore* keys) {
  WorkbenchSettings out = defaults;
  readBackend(s, "vlm", out.vlm);
  readBackend(s, "slm", out.slm);
  out.supervisorKind = readString(s, "supervisor/kind", out.supervisorKind);
  out.rememberApiKey = s.value("remember_api_key", out.rememberApiKey).toBool();
  if (out.rememberApiKey) {
    out.vlm.apiKey = readKey(s, "vlm", keys, defaults.vlm.apiKey);
    out.slm.apiKey = readKey(s, "slm", keys, defaults.slm.apiKey);
  }
  plan::VerifierSettings& c = out.limits;
  c.maxForceN = readNumber(s, "robot/max_grip_force_n", c.maxForceN);
  c.fragileForceN = readNumber(s, "robot/fragile_grip_force_n", c.fragileForceN);
  c.obstacleClearance = readNumber(s, "robot/min_obstacle_distance_m", c.obstacleClearance);
  for (int a = 0; a < 3; ++a) {
    const std::string axis(1, "xyz"[a]);
    c.safeZone.min[a] = readNumber(s, ("robot/safe_min_" + axis).c_str(), c.safeZone.min[a]);
    c.safeZone.max[a] = readNumber(s, ("robot/safe_max_" + axis).c_str(), c.safeZone.max[a]);
  }
  out.weights = readString(s, "confidence/weights", out.weights);
  out.promptsFolder = readString(s, "prompts/folder", out.promptsFolder);
  out.strategy = readString(s, "loop/strategy", out.strategy);
  out.maxIterations = static_cast<int>(readNumber(s, "loop/max_iterations", out.maxIterations));
  out.tau = readNumber(s, "loop/tau", out.tau);
  out.archivePath = readString(s, "archive/path", out.archivePath);
  out.outboxFolder = readString(s, "robot/outbox", out.outboxFolder);
  out.robotTarget = readString(s, "robot/target", out.robotTarget);
  out.rosbridgeUrl = readString(s, "robot/rosbridge_url", out.rosbridgeUrl);
  out.rosPlanTopic = readString(s, "robot/plan_topic", out.rosPlanTopic);
  out.rosStatusTopic = readString(s, "robot/status_topic", out.rosStatusTopic);
  out.rosStopTopic = readString(s, "robot/stop_topic", out.rosStopTopic);
  out.rosTargetsTopic = readString(s, "robot/targets_topic", out.rosTargetsTopic);
  out.rosStartService = readString(s, "robot/start_service", out.rosStartService);
  out.rosStopService = readString(s, "robot/stop_service", out.rosStopService);
  out.operatorName = readString(s, "robot/operator", out.operatorName);
  out.allowUnsignedApprovals = s.value("robot/allow_unsigned_approvals", out.allowUnsignedApprovals).toBool();
  out.watchRateHz = readNumber(s, "robot/watch_rate_hz", out.watchRateHz);
  out.watchToleranceM = readNumber(s, "robot/watch_tolerance_m", out.watchToleranceM);
  out.rgbdDepthScale = readNumber(s, "rgbd/depth_scale", out.rgbdDepthScale);
  out.rgbdIntrinsics = readString(s, "rgbd/intrinsics", out.rgbdIntrinsics);
  out.imageFormat = readString(s, "vlm/image_format", out.imageFormat);
  out.workspace = readString(s, "perception/workspace", out.workspace);
  if (!out.validate()) return defaults;  // a hand-edited store never leaves nonsense in force
  return out;
}

Status saveSettings(QSettings& s, const WorkbenchSettings& in, ApiKeyStore* keys) {
  writeBackend(s, "vlm", in.vlm);
  writeBackend(s, "slm", in.slm);
  s.setValue("supervisor/kind", qs(in.supervisorKind));
  s.setValue("remember_api_key", in.rememberApiKey);
  const plan::VerifierSettings& c = in.limits;
  s.setValue("robot/max_grip_force_n", c.maxForceN);
  s.setValue("robot/fragile_grip_force_n", c.fragileForceN);
  s.setValue("robot/min_obstacle_distance_m", c.obstacleClearance);
  for (int a = 0; a < 3; ++a) {
    const QString axis(QChar("xyz"[a]));
    s.setValue("robot/safe_min_" + axis, c.safeZone.min[a]);
    s.setValue("robot/safe_max_" + axis, c.safeZone.max[a]);
  }
  s.setValue("confidence/weights", qs(in.weights));
  s.setValue("prompts/folder", qs(in.promptsFolder));
  s.setValue("loop/strategy", qs(in.strategy));
  s.setValue("loop/max_iterations", in.maxIterations);
  s.setValue("loop/tau", in.tau);
  s.setValue("archive/path", qs(in.archivePath));
  s.setValue("robot/outbox", qs(in.outboxFolder));
  s.setValue("robot/target", qs(in.robotTarget));
  s.setValue("robot/rosbridge_url", qs(in.rosbridgeUrl));
  s.setValue("robot/plan_topic", qs(in.rosPlanTopic));
  s.setValue("robot/status_topic", qs(in.rosStatusTopic));
  s.setValue("robot/stop_topic", qs(in.rosStopTopic));
  s.setValue("robot/targets_topic", qs(in.rosTargetsTopic));
  s.setValue("robot/start_service", qs(in.rosStartService));
  s.setValue("robot/stop_service", qs(in.rosStopService));
  s.setValue("robot/operator", qs(in.operatorName));
  s.setValue("robot/allow_unsigned_approvals", in.allowUnsignedApprovals);
  s.setValue("robot/watch_rate_hz", in.watchRateHz);
  s.setValue("robot/watch_tolerance_m", in.watchToleranceM);
  s.setValue("rgbd/depth_scale", in.rgbdDepthScale);
  s.setValue("rgbd/intrinsics", qs(in.rgbdIntrinsics));
  s.setValue("vlm/image_format", qs(in.imageFormat));
  s.setValue("perception/workspace", qs(in.workspace));
  s.sync();
  if (!keys) return {};
  for (const auto& [account, config] : {std::pair{"vlm", &in.vlm}, std::pair{"slm", &in.slm}}) {
    const bool keep = in.rememberApiKey && !config->apiKey.empty();
    if (auto st = keep ? keys->save(account, config->apiKey) : keys->forget(account); !st)
      return makeError(std::string("API key of the ") + account + ": " + st.error());
  }
  return {};
}

ApiKeyStore keyStoreBeside(const QSettings& store) {
  return ApiKeyStore(QStringLiteral("Groundwork"),
                     QFileInfo(store.fileName()).absolutePath() + QStringLiteral("/keys"));
}

Result<WorkbenchSettings> settingsFromJson(const nlohmann::json& j, const WorkbenchSettings& base) {
  if (!j.is_object()) return makeError("settings: expected a JSON object");
  WorkbenchSettings s = base;
  try {
    if (j.contains("vlm_backend")) s.vlm.kind = j.at("vlm_backend").get<std::string>();
    if (j.contains("vlm_model")) s.vlm.model = j.at("vlm_model").get<std::string>();
    if (j.contains("supervisor")) s.supervisorKind = j.at("supervisor").get<std::string>();
    if (j.contains("strategy")) s.strategy = j.at("strategy").get<std::string>();
    if (j.contains("robot_target")) s.robotTarget = j.at("robot_target").get<std::string>();
    if (j.contains("rosbridge_url")) s.rosbridgeUrl = j.at("rosbridge_url").get<std::string>();
    if (j.contains("weights")) s.weights = j.at("weights").get<std::string>();
    if (j.contains("image_format")) s.imageFormat = j.at("image_format").get<std::string>();
    if (j.contains("max_iterations")) s.maxIterations = j.at("max_iterations").get<int>();
    if (j.contains("tau")) s.tau = j.at("tau").get<double>();
    if (j.contains("max_grip_force_n")) s.limits.maxForceN = j.at("max_grip_force_n").get<double>();
    if (j.contains("fragile_grip_force_n"))
      s.limits.fragileForceN = j.at("fragile_grip_force_n").get<double>();
    if (j.contains("min_obstacle_distance_m"))
      s.limits.obstacleClearance = j.at("min_obstacle_distance_m").get<double>();
    if (j.contains("safe_zone")) {
      auto lo = vec3(j.at("safe_zone").value("min", nlohmann::json()), "safe_zone.min");
      auto hi = vec3(j.at("safe_zone").value("max", nlohmann::json()), "safe_zone.max");
      if (!lo) return Error{lo.error()};
      if (!hi) return Error{hi.error()};
      s.limits.safeZone.min = *lo;
      s.limits.safeZone.max = *hi;
    }
    if (j.contains("rgbd_depth_scale")) s.rgbdDepthScale = j.at("rgbd_depth_scale").get<double>();
    if (j.contains("rgbd_intrinsics")) s.rgbdIntrinsics = j.at("rgbd_intrinsics").get<std::string>();
    if (j.contains("workspace")) s.workspace = j.at("workspace").get<std::string>();
    if (j.contains("watch_rate_hz")) s.watchRateHz = j.at("watch_rate_hz").get<double>();
    if (j.contains("watch_tolerance_m")) s.watchToleranceM = j.at("watch_tolerance_m").get<double>();
  } catch (const nlohmann::json::exception& e) {
    return makeError(std::string("settings: ") + e.what());
  }
  if (auto st = s.validate(); !st) return makeError("settings: " + st.error());
  return s;
}

WorkbenchSettings defaultSettings() {
  WorkbenchSettings base;
  initResources();
  QFile file(QStringLiteral(":/groundwork/settings/defaults.json"));
  if (!file.open(QIODevice::ReadOnly)) return base;
  const QByteArray bytes = file.read(1 << 20);
  const auto j = parseJsonOrDiscarded(std::string_view(bytes.constData(), std::size_t(bytes.size())), "the default settings");
  auto s = settingsFromJson(j, base);
  return s ? *s : base;
}

}  // namespace gw::ui
