// Inputs of the plan commands: the scene (perceived first when it is a scene description), the
// image for the model, plan files in every form groundwork writes, and the verifier settings.
#include "commands/plan_inputs.h"

#include "commands/cli.h"
#include "core/json_limits.h"
#include "loop/executed_prefix.h"
#include "core/files.h"
#include "document/input_source.h"
#include "perception/perception.h"
#include "prompts/prompt_builder.h"

#include <QStringList>

#include <cstdio>

namespace gw::app {

bool isSceneDescription(const std::string& path) {
  auto text = readFile(path, 64ull * 1024 * 1024);
  if (!text) return false;
  auto j = parseJsonBounded(*text, path);
  return j && j->is_object() && (j->contains("input") || j->contains("sequence")) && !j->contains("image_size");
}

Result<PlanScene> resolvePlanScene(const std::string& path, const std::string& perceiveDir,
                                   const std::string& segmenterChoice) {
  if (!isSceneDescription(path)) {
    if (!segmenterChoice.empty())
      return makeError("--segmenter: " + path + " is a perceived scene.json, not a scene description to segment");
    return PlanScene{path, ""};
  }
  // The same input handling as `groundwork perceive --scene FILE [--segmenter S]`.
  QCommandLineParser p;
  addInputOptions(p);
  QStringList args{"groundwork", "--scene", QString::fromStdString(path)};
  if (!segmenterChoice.empty()) args << "--segmenter" << QString::fromStdString(segmenterChoice);
  p.parse(args);
  auto loaded = loadInput(p);
  if (auto* e = std::get_if<InputError>(&loaded)) return makeError(e->message);
  LoadedInput& input = std::get<LoadedInput>(loaded);
  auto segmenter = document::makeSegmenter(input.segmenter, input.masksPath, input.naming);
  if (!segmenter) return Error{segmenter.error()};
  auto result = perception::runPerception(input.frame, historyPointers(input), **segmenter, perception::PerceptionOptions{});
  if (!result) return makeError(path + ": perceiving the scene description failed: " + result.error());
  if (auto st = perception::writePerceptionOutputs(*result, perceiveDir); !st) return Error{st.error()};
  std::fprintf(stderr, "groundwork: %s is a scene description, perceived it first: %s/scene.json (%zu objects)\n",
               path.c_str(), perceiveDir.c_str(), result->markers.size());
  return PlanScene{perceiveDir + "/scene.json", perceiveDir + "/annotated.png"};
}

void addSceneSegmenterOption(QCommandLineParser& parser) {
  parser.addOption({"segmenter", "For a scene description: segment it with onnx:MODEL.onnx[:CLASSES.txt] "
                                 "(as 'groundwork perceive --segmenter').", "S"});
}

std::string sceneDescriptionRefusal(const std::string& path) {
  return path + " is a scene description, not a perceived scene.json: run 'groundwork perceive --scene " + path +
         " --out DIR' and use DIR/scene.json";
}

Result<models::ChatImage> loadChatImage(const std::string& path) {
  auto bytes = readFile(path, 64ull * 1024 * 1024);
  if (!bytes) return Error{bytes.error()};
  models::ChatImage image;
  image.bytes = std::move(bytes.value());
  if (image.bytes.rfind("\x89PNG", 0) == 0) image.mimeType = "image/png";
  else if (image.bytes.rfind("\xFF\xD8", 0) == 0) image.mimeType = "image/jpeg";
  else return makeError(path + ": not a PNG or JPEG image");
  return image;
}

Result<plan::Plan> readPlanFile(const std::string& path) {
  auto text = readFile(path, 64ull * 1024 * 1024);
  if (!text) return Error{text.error()};
  // Bounded nesting: a plan file nested 100,000 deep is refused while it is read.
  auto parsed = parseJsonBounded(*text, path);
  if (!parsed) return Error{parsed.error()};
  return loop::planOfPlanFile(*parsed, path);  // a plan, or session.json's plan (fuzz/fuzz_replan_plan.cpp)
}

Result<plan::VerifierSettings> readVerifierSettingsFile(const std::string& path) {
  auto text = readFile(path, 1024 * 1024);
  if (!text) return Error{text.error()};
  auto j = parseJsonBounded(*text, path);
  if (!j) return Error{j.error()};
  auto parsed = plan::verifierSettingsFromJson(*j);
  if (!parsed) return makeError(path + ": " + parsed.error());
  return parsed;
}

void addVerifierOptions(QCommandLineParser& parser, const char* settingsOption) {
  parser.addOptions({
      {settingsOption, "Verifier settings JSON (safe_zone, max_force, fragile_force, "
                       "obstacle_clearance, ...).", "FILE"},
      {"home", "Effector position before the first step, x,y,z in metres.", "X,Y,Z"},
      {"arm", "The arm whose reach is checked: panda, none, or a URDF file (with --base-link "
              "and --tip-link).", "ARM", "panda"},
      {"base-link", "URDF link of the robot base frame (--arm FILE.urdf).", "LINK"},
      {"tip-link", "URDF link of the tool centre point (--arm FILE.urdf).", "LINK"},
  });
}

Result<std::shared_ptr<const robot::ArmModel>> readArm(const QCommandLineParser& parser) {
  const std::string arm = opt(parser, "arm");
  if (arm == "none") return std::shared_ptr<const robot::ArmModel>();
  if (arm == "panda" || arm.empty())
    return std::shared_ptr<const robot::ArmModel>(
        std::make_shared<robot::ArmModel>(robot::ArmModel::panda()));
  if (!parser.isSet("base-link") || !parser.isSet("tip-link"))
    return makeError("--arm " + arm + ": a URDF arm needs --base-link and --tip-link");
  auto model = robot::ArmModel::fromUrdf(arm, opt(parser, "base-link"),
                                         opt(parser, "tip-link"));
  if (!model) return Error{model.error()};
  return std::shared_ptr<const robot::ArmModel>(
      std::make_shared<robot::ArmModel>(std::move(model.value())));
}

Result<plan::VerifierSettings> readVerifierSettings(const QCommandLineParser& parser,
                                                    const char* settingsOption) {
  plan::VerifierSettings settings;
  if (parser.isSet(settingsOption)) {
    auto file = readVerifierSettingsFile(opt(parser, settingsOption));
    if (!file) return Error{file.error()};
    settings = *file;
  }
  if (parser.isSet("home")) {
    const QStringList parts = parser.value("home").split(',');
    bool ok = parts.size() == 3;
    Eigen::Vector3d home;
    for (int i = 0; ok && i < 3; ++i) {
      const auto v = numberOption(parts[i].trimmed().toStdString(), "home", -100, 100);  // finite metres
      ok = bool(v);
      if (ok) home[i] = *v;
    }
    if (!ok)
      return makeError("--home: expected x,y,z in metres, got '" +
                       opt(parser, "home") + "'");
    settings.home = home;
  }
  auto arm = readArm(parser);
  if (!arm) return Error{arm.error()};
  if (*arm) settings.reachable = robot::reachabilityCheck(*arm);
  return settings;
}

Result<loop::LoopSettings> readLoopSettings(const QCommandLineParser& p, bool withRoiEpsilon) {
  loop::LoopSettings s;
  auto iters = integer(p, "max-iters", 1, 100);
  auto tau = number(p, "tau", 0, 0.999);
  if (!iters) return Error{iters.error()};
  if (!tau) return Error{tau.error()};
  s.maxIterations = static_cast<int>(*iters);
  s.tau = *tau;
  if (withRoiEpsilon) {
    auto eps = number(p, "eps", 0, 10000);
    if (!eps) return Error{eps.error()};
    s.roiEpsilonPx = *eps;
  }
  s.strategy = opt(p, "strategy");
  if (!prompts::isVlmStrategy(s.strategy))
    return makeError("--strategy: " + prompts::vlmStrategyList() + ", not '" + s.strategy + "'");
  s.fallback = !p.isSet("no-fallback");
  auto verifier = readVerifierSettings(p, "verifier-settings");
  if (!verifier) return Error{verifier.error()};
  s.verifier = *verifier;
  return s;
}

}  // namespace gw::app
