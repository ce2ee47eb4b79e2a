// The workbench's perceived scene as panels see it: the current SceneState (markers, masks,
// confidence, the frame) and the operator's edits of it, moving a marker and naming an object.
// An interface: the Workbench implements it (workbench_facets.h); a panel's test may give a fake.
#pragma once

#include "core/result.h"
#include "document/scene_state.h"

#include <Eigen/Geometry>

#include <QObject>
#include <QPoint>
#include <QString>

#include <memory>

namespace gw::ui {

class SceneFacet : public QObject {
  Q_OBJECT

 public:
  virtual std::shared_ptr<const document::SceneState> current() const = 0;  // null before a frame is perceived
  // The frame has no camera_to_base (a raw PCD, a TUM pair) and no calibration was applied: the
  // base frame is the camera's, which the sensor status and the 3D view say.
  virtual bool baseIsCamera() const = 0;
  // The operator dragged a marker (image pixels). Re-picks and marks the object corrected: one
  // undo step on the plan editor's stack, as plan edits and names are.
  virtual Status moveMarker(int objectIndex, QPoint pixel) = 0;
  // The operator names object `objectIndex` and marks it fragile or not: one undo step on the
  // plan editor's stack (Ctrl+Z); the name reaches the scene, the next prompt and the archive.
  virtual Status renameObject(int objectIndex, const QString& name, bool fragile) = 0;
  // A calibration applied to the input: every frame's camera_to_base moves so that the frame
  // shown sits at `cameraToBase`, and the frame is perceived again. One undo step on the plan
  // editor's stack. `label` ("calibrated from board.png", "table frame: a GUESS") joins the
  // input's description, so the sensor status says what the base frame is.
  virtual Status applyCameraToBase(const Eigen::Isometry3d& cameraToBase, const QString& label) = 0;

 signals:
  void sceneChanged(bool newFrame);  // false: only markers moved or objects were named

 protected:
  explicit SceneFacet(QObject* parent = nullptr) : QObject(parent) {}
};

}  // namespace gw::ui
