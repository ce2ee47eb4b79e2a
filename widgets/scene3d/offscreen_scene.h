// The VTK side of the 3D view: an offscreen render window (GLX, PLATFORM.md) holding the cloud,
// the marker spheres, the base axes, the path polyline and the gripper glyphs, rendered into a
// QImage. The camera is driven here (orbit, pan, zoom, reset) so that the widget stays thin.
#pragma once

#include "scene3d/scene_geometry.h"

#include <QImage>
#include <QPointF>

#include <memory>
#include <optional>

namespace gw::ui {

// True when an X display can be opened: VTK's GLX window aborts the process without one.
bool renderingAvailable();

class OffscreenScene {
 public:
  OffscreenScene();
  ~OffscreenScene();
  OffscreenScene(const OffscreenScene&) = delete;
  OffscreenScene& operator=(const OffscreenScene&) = delete;

  // Rebuilds every actor. `resetCamera` puts the camera where the sensor was.
  void setGeometry(const SceneGeometry& geometry, CloudColoring coloring, bool resetCamera,
                   const Eigen::Isometry3d& cameraToBase);
  void setHighlight(std::optional<Eigen::Vector3d> point);
  void setPicked(std::optional<Eigen::Vector3d> point);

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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;

  void setWorkspace(const SceneGeometry& geometry);
};

}  // namespace gw::ui
