// The VTK side of the 3D view: an offscreen render window (GLX, docs/architecture.md) holding the cloud,
// the marker spheres, the base axes, the path polyline and the gripper glyphs, and the arm with the
// step it is on, rendered into a QImage. The camera is driven here (orbit, pan, zoom, reset) so
// that the widget stays thin.
#pragma once

#include "document/scene_geometry.h"

#include <QImage>
#include <QPointF>

#include <memory>
#include <optional>
#include <string>

namespace gw::ui {

// An X connection for one render window (Display*, closed when the last owner lets go), opened
// with a few tries since an X server refuses connections while it resets; null when none opens.
std::shared_ptr<void> openRenderDisplay();
// True when an X display could be opened once in this process (asked once, then remembered).
bool renderingAvailable();

// What the renderer holds, for tests that check what an update rebuilt.
struct SceneCounts {
  int props = 0;        // view props in the renderer (the arm's group counts as one)
  int armParts = 0;     // actors in the arm's group
  int cloudBuilds = 0;  // times the cloud actor was built
};

struct CameraPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), focalPoint = Eigen::Vector3d::Zero(),
                  viewUp = Eigen::Vector3d::Zero();
};

class OffscreenScene {
 public:
  // A scene on its own X connection; null when no X display opens (VTK's GLX window would abort
  // the process on a failed connection of its own).
  static std::unique_ptr<OffscreenScene> create();
  explicit OffscreenScene(std::shared_ptr<void> display);
  ~OffscreenScene();
  OffscreenScene(const OffscreenScene&) = delete;
  OffscreenScene& operator=(const OffscreenScene&) = delete;

  // Rebuilds every actor. `resetCamera` puts the camera where the sensor was.
  void setGeometry(const document::SceneGeometry& geometry, document::CloudColoring coloring, bool resetCamera,
                   const Eigen::Isometry3d& cameraToBase);
  void setHighlight(std::optional<Eigen::Vector3d> point);
  void setPicked(std::optional<Eigen::Vector3d> point);
  // The arm in its own group of actors: an update moves (or, when its parts change, replaces)
  // only those, never the cloud, so it can follow a running arm many times a second. Kept over
  // setGeometry. nullopt hides it.
  void setArm(const std::optional<document::ArmGlyph>& arm);
  // Rings the waypoint of plan row `row` (the last move_to at or before it, so a grasp rings the
  // point it grasps at); nullopt clears it. Kept over setGeometry, which may move the waypoint.
  void setCurrentStep(std::optional<std::size_t> row);

  QImage render(int width, int height);
  // Where a base-frame point lands in the last rendered image; nullopt when behind the camera or
  // off the image.
  std::optional<QPointF> project(const Eigen::Vector3d& p) const;
  // The cloud point under an image position, picked in the last rendered view.
  std::optional<Eigen::Vector3d> pick(QPointF imagePos);

  void orbit(double dxDeg, double dyDeg);
  void pan(double dxPx, double dyPx);
  void zoom(double factor);
  void resetCamera();

  SceneCounts counts() const;
  CameraPose camera() const;
  // The OpenGL renderer that draws (for example "llvmpipe (LLVM 15.0.6, 256 bits)"); empty before
  // the first render.
  std::string rendererName() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;

  void setWorkspace(const document::SceneGeometry& geometry);
  void fitFramedBox();
  void placeStepMarker();
};

}  // namespace gw::ui
