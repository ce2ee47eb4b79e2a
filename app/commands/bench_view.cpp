// groundwork bench view: the 3D view's frame rate with a large cloud, as the operator orbits it:
// the cloud of a perceived frame (copies of its points, each shifted 2 mm, until --points), drawn
// by the view's own VTK scene (widgets/scene3d/offscreen_scene.h) at the dock's size, the camera
// turned 2 degrees per picture as a mouse drag turns it; then the simulated Panda moving in that
// view (one arm update, and the update with its picture, as while a run plays); and the image
// view's repaint of the perceived frame at 800x600. Wall time per picture: the renderer
// (llvmpipe under Xvfb) draws on its own threads, so this thread's CPU time would miss it. Needs
// an X display (run it under xvfb-run).
#include "commands/bench.h"
#include "commands/cli.h"
#include "commands/locations.h"

#include "bench/timing.h"
#include "document/scene_geometry.h"
#include "document/scene_state.h"
#include "image/image_view.h"
#include "perception/perception.h"
#include "robot/arm_model.h"
#include "robot/sim_arm.h"
#include "scene3d/offscreen_scene.h"

#include <QApplication>

#include <opencv2/core.hpp>

#include <chrono>

namespace gw::app {

namespace {

// Copies of the frame's points, each copy shifted 2 mm along x, until there are `wanted`.
void growTo(document::CloudPoints& cloud, std::size_t wanted) {
  const std::size_t original = cloud.base.size();
  if (original == 0) return;
  for (std::size_t copy = 1; cloud.base.size() < wanted; ++copy)
    for (std::size_t i = 0; i < original && cloud.base.size() < wanted; ++i) {
      cloud.base.push_back(cloud.base[i] + Eigen::Vector3f(0.002f * float(copy), 0, 0));
      cloud.rgb.push_back(cloud.rgb[i]);
      cloud.confidence.push_back(cloud.confidence[i]);
    }
  cloud.base.resize(std::min(cloud.base.size(), wanted));
  cloud.rgb.resize(cloud.base.size());
  cloud.confidence.resize(cloud.base.size());
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct ArmFigures {
  double updateMs = 0;  // median of one arm update (the glyph handed to the scene)
  double frameMs = 0;   // median of the update and the picture after it
};

// The Panda swinging its first joint 1 degree per picture, its gripper closing, drawn in `scene`.
ArmFigures timeArm(ui::OffscreenScene& scene, const plan::Scene& planScene, int width, int height, int frames) {
  const robot::ArmModel panda = robot::ArmModel::panda();
  std::vector<double> update, frame;
  for (int i = 0; i < frames; ++i) {
    robot::ArmState state;
    state.joints = panda.home();
    state.joints[0] += 0.0174533 * i;
    state.linkFrames = panda.linkFrames(state.joints);
    state.tcp = state.linkFrames.back();
    state.gripperOpening = 0.08 * (1.0 - double(i % 20) / 20.0);
    const auto t0 = std::chrono::steady_clock::now();
    scene.setArm(document::armGlyph(state, planScene));
    update.push_back(msSince(t0));
    (void)scene.render(width, height);
    frame.push_back(msSince(t0));
  }
  return {bench::median(update), bench::median(frame)};
}

// The image view's repaint of the perceived frame with its default layers, at 800x600.
double timeImageView(std::shared_ptr<const document::SceneState> state, int frames) {
  ui::ImageView view;
  view.resize(800, 600);
  view.setScene(std::move(state));
  (void)view.grab();  // the first paint builds the scaled image
  std::vector<double> wall;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    (void)view.grab();
    wall.push_back(msSince(t0));
  }
  return bench::median(wall);
}

}  // namespace

int benchView(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({{"pcd", "Organized colour PCD whose perceived cloud is drawn.", "FILE",
                 QString::fromStdString(samplePcd())},
                {"points", "Points drawn (the frame's, copied until there are this many).", "N", "300000"},
                {"size", "Picture size, WIDTHxHEIGHT (default: the 3D dock's size hint).", "WxH", "640x480"},
                {"frames", "Pictures rendered while orbiting (median reported).", "N", "60"},
                {"out", "Also write the JSON line to this file.", "FILE", "bench_view.json"}});
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Benchmarks the 3D view's frame rate with a large cloud (needs an X display)."))
    return *code;
  const auto pointsOption = integer(p, "points", 1, 5'000'000);
  if (!pointsOption) return usage(pointsOption.error());
  const auto framesOption = integer(p, "frames", 1, 10000);
  if (!framesOption) return usage(framesOption.error());
  const long points = long(*pointsOption);
  const int frames = int(*framesOption);
  const QStringList size = p.value("size").split(QLatin1Char('x'));
  const auto side = [&](int i) {
    return integerOption(size.size() == 2 ? size[i].toStdString() : "", "size", 16, 4096);
  };
  if (!side(0) || !side(1)) return usage("--size: expected WIDTHxHEIGHT, each 16..4096");
  const int width = int(*side(0)), height = int(*side(1));
  if (!ui::renderingAvailable())
    return fail("bench view needs an X display for the 3D view's renderer: run it under "
                "xvfb-run -a -s \"-noreset -screen 0 1600x1200x24\"");
  QApplication application(argc, argv);  // the image view is a widget

  cv::setNumThreads(1);
  auto frame = openFrame("pcd", {opt(p, "pcd")});
  if (!frame) return fail(frame.error());
  segmentation::TabletopSegmenter segmenter;
  auto perceived = perception::runPerception(*frame, {}, segmenter, perception::PerceptionOptions{});
  if (!perceived) return fail(perceived.error());
  auto state = document::SceneState::create(std::move(perceived).value());
  if (!state) return fail(state.error());
  document::SceneGeometry geometry = document::sceneGeometry(state->get(), nullptr, std::size_t(points));
  const std::size_t framePoints = geometry.cloud.base.size();
  growTo(geometry.cloud, std::size_t(points));

  auto ownScene = ui::OffscreenScene::create();
  if (!ownScene) return fail("bench view: the X display did not open for the 3D view's renderer");
  ui::OffscreenScene& scene = *ownScene;
  auto t0 = std::chrono::steady_clock::now();
  scene.setGeometry(geometry, document::CloudColoring::Rgb, true, (*state)->frame().cameraToBase);
  const double buildMs = msSince(t0);
  t0 = std::chrono::steady_clock::now();
  (void)scene.render(width, height);
  const double firstMs = msSince(t0);
  std::vector<double> wall;
  const double cpu0 = bench::threadCpuMs();
  const auto all0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    scene.orbit(2.0, 0.0);
    t0 = std::chrono::steady_clock::now();
    (void)scene.render(width, height);
    wall.push_back(msSince(t0));
  }
  const double totalMs = msSince(all0), cpuMs = (bench::threadCpuMs() - cpu0) / frames;
  const double medianMs = bench::median(wall);
  const ArmFigures arm = timeArm(scene, (*state)->planScene(), width, height, frames);
  const double imageViewMs = timeImageView(*state, frames);
  nlohmann::json line = {{"bench", "view"},
                         {"points", geometry.cloud.base.size()},
                         {"frame_points", framePoints},
                         {"size", std::to_string(width) + "x" + std::to_string(height)},
                         {"renderer", scene.rendererName()},
                         {"build_ms", buildMs},
                         {"first_render_ms", firstMs},
                         {"render_ms", medianMs},
                         {"fps", medianMs > 0 ? 1000.0 / medianMs : 0.0},
                         {"fps_overall", totalMs > 0 ? 1000.0 * frames / totalMs : 0.0},
                         {"thread_cpu_ms_per_picture", cpuMs},
                         {"arm_update_ms", arm.updateMs},
                         {"arm_frame_ms", arm.frameMs},
                         {"image_view_ms", imageViewMs},
                         {"target_fps", 20},
                         {"frames", frames}};
  return bench::report(line, opt(p, "out")) ? 0 : 1;
}

}  // namespace gw::app
