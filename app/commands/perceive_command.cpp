// groundwork perceive: sensor data -> annotated.png, confidence.png, scene.json, cloud_base.pcd.
#include "commands/cli.h"
#include "core/numbers.h"
#include "commands/commands.h"

#include "document/input_source.h"
#include "perception/perception.h"
#include "sensors/camera_to_base_file.h"

#include <cstdio>
#include <variant>

namespace gw::app {

int runPerceive(int argc, char** argv) {
  QCommandLineParser p;
  addInputOptions(p);
  p.addOptions({
      {"weights", "Confidence weights: default|precision|dynamic|cluttered|l1,l2,l3,l4.", "W",
       "default"},
      {"ground", "Ground removal after segmentation: none|cone-cells|ransac.", "M", "none"},
      {"equalize", "Histogram-equalise the colour image first."},
      {"max-depth", "Drop points farther than this many metres.", "M"},
      {"camera-to-base", "The camera-to-base transform from this file (what groundwork calibrate writes, "
                         "or a 4x4 matrix) instead of the input's.", "FILE.json"},
      {"workspace", "Objects only inside this box of the robot base frame (metres; default: the arm's "
                    "reach above the support plane with camera_to_base, else all the sensor sees).",
       "xmin,ymin,zmin,xmax,ymax,zmax"},
      {"out", "Output folder (created).", "DIR"},
  });
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Runs the perception stages on one frame and writes DIR/annotated.png, "
                              "DIR/confidence.png, DIR/scene.json, DIR/labels.png and DIR/cloud_base.pcd."))
    return *code;
  if (!p.isSet("out")) return usage("--out DIR is required");

  perception::PerceptionOptions options;
  auto weights = confidence::parseWeights(opt(p, "weights"));
  if (!weights) return usage(weights.error());
  options.confidence.weights = *weights;
  const QString ground = p.value("ground");
  if (ground == "cone-cells") options.ground = perception::GroundRemoval::ConeCells;
  else if (ground == "ransac") options.ground = perception::GroundRemoval::Ransac;
  else if (ground != "none") return usage("--ground: expected none, cone-cells or ransac");
  options.equalizeColour = p.isSet("equalize");
  if (p.isSet("max-depth")) {
    const auto maxDepth = number(p, "max-depth", 0.01, 1000);
    if (!maxDepth) return usage(maxDepth.error());
    options.maxDepthM = *maxDepth;
  }

  segmentation::TabletopParams segmenterParams;
  if (p.isSet("workspace")) {
    auto box = segmentation::parseWorkspace(opt(p, "workspace"));
    if (!box) return usage("--workspace: " + box.error());
    segmenterParams.workspace = *box;
  }

  auto loaded = loadInput(p);
  if (auto* e = std::get_if<InputError>(&loaded)) return e->isUsageError ? usage(e->message) : fail(e->message);
  LoadedInput& input = std::get<LoadedInput>(loaded);
  if (input.scene && input.scene->cameraToBaseGuess && !p.isSet("camera-to-base"))
    std::printf("camera_to_base from the scene's camera_to_base_file is a GUESS (a table frame, not a calibration)\n");
  if (p.isSet("camera-to-base")) {
    auto calibrated = sensors::loadCameraToBaseFile(opt(p, "camera-to-base"));
    if (!calibrated) return fail(calibrated.error());
    // The earlier frames keep their motion relative to this one (a sequence's trajectory).
    const Eigen::Isometry3d correction = calibrated->cameraToBase * input.frame.cameraToBase.inverse();
    for (Frame& f : input.history) f.cameraToBase = correction * f.cameraToBase;
    input.frame.cameraToBase = calibrated->cameraToBase;
    if (calibrated->guess)
      std::printf("camera_to_base from %s is a GUESS%s\n", opt(p, "camera-to-base").c_str(),
                  calibrated->note.empty() ? "" : (": " + calibrated->note).c_str());
  }
  auto segmenter = document::makeSegmenter(input.segmenter, input.masksPath, input.naming, segmenterParams);
  if (!segmenter) return fail(segmenter.error());
  const std::vector<const Frame*> history = historyPointers(input);
  auto result = perception::runPerception(input.frame, history, **segmenter, options);
  if (!result) return fail(result.error());
  const std::string out = opt(p, "out");
  if (auto st = perception::writePerceptionOutputs(*result, out); !st) return fail(st.error());

  std::printf("perceived %s (%dx%d, %zu previous frames, segmenter %s)\n", result->frame.source.c_str(),
              result->frame.width(), result->frame.height(), history.size(),
              result->segmenterName.c_str());
  for (const auto& m : result->markers)
    std::printf("  %-36s C=%s  mask %d px\n", markers::markerLabel(m).c_str(),
                formatFixed(m.hasMarker() ? m.marker().confidence : 0.0, 3).c_str(), m.maskPixels);
  std::printf("wrote %s/annotated.png, %s/confidence.png, %s/scene.json, %s/labels.png, %s/cloud_base.pcd\n",
              out.c_str(), out.c_str(), out.c_str(), out.c_str(), out.c_str());
  return 0;
}

}  // namespace gw::app
