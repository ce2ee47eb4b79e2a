// Inputs shared by the commands that handle plans: the scene (a perceived scene.json, or a scene
// description perceived first), the image sent to a model, a plan file in any of the forms
// groundwork writes, the verifier's settings (with the arm whose reach it checks).
#pragma once

#include "core/result.h"
#include "loop/loop.h"
#include "models/backend.h"
#include "plan/plan.h"
#include "plan/verifier.h"
#include "robot/arm_model.h"

#include <QCommandLineParser>

#include <memory>
#include <string>

namespace gw::app {

// True when `path` is a scene description (the JSON that names sensor inputs: "input" or
// "sequence", see docs/formats.md) rather than the scene.json that `groundwork perceive` writes.
bool isSceneDescription(const std::string& path);

// The scene a plan command works on. `scenePath` is the perceived scene.json; `imagePath` its
// annotated image when it was perceived here (empty otherwise).
struct PlanScene {
  std::string scenePath;
  std::string imagePath;
};

// A perceived scene.json is used as it is. A scene description is perceived first (default
// options, as `groundwork perceive --scene`, with `segmenter` as its --segmenter) into
// `perceiveDir`, and a line on stderr says so. A segmenter given for a perceived scene.json is an
// error: there is nothing left to segment.
Result<PlanScene> resolvePlanScene(const std::string& path, const std::string& perceiveDir,
                                   const std::string& segmenter = "");

// --segmenter S, for a scene description that is perceived first (as perceive's option).
void addSceneSegmenterOption(QCommandLineParser& parser);

// The one-line refusal for commands that must bind a perceived scene file (approve).
std::string sceneDescriptionRefusal(const std::string& path);

// A PNG or JPEG file, its type read from its first bytes.
Result<models::ChatImage> loadChatImage(const std::string& path);

// A plan file is the VLM's answer itself, the output of `groundwork ask` ({"parsed": ...}) or a
// session.json of `groundwork plan` ({"final_plan": ...}).
Result<plan::Plan> readPlanFile(const std::string& path);

// Verifier settings JSON (see plan::verifierSettingsFromJson).
Result<plan::VerifierSettings> readVerifierSettingsFile(const std::string& path);

// Adds `settingsOption` (a verifier settings file), --home, --arm, --base-link and --tip-link.
void addVerifierOptions(QCommandLineParser& parser, const char* settingsOption);

// The arm named by --arm: "panda" (the default), "none" (no reachability check) or a URDF file
// with --base-link and --tip-link. nullptr for "none".
Result<std::shared_ptr<const robot::ArmModel>> readArm(const QCommandLineParser& parser);

// The settings file, --home, and the arm's reachability check.
Result<plan::VerifierSettings> readVerifierSettings(const QCommandLineParser& parser,
                                                    const char* settingsOption);

// The supervised loop's settings of `plan` and `replan`: --max-iters, --tau, --strategy,
// --no-fallback, --verifier-settings (and the verifier options) and, with `withRoiEpsilon`, --eps.
Result<loop::LoopSettings> readLoopSettings(const QCommandLineParser& p, bool withRoiEpsilon);

}  // namespace gw::app
