// The 3D view widget: paints the offscreen VTK rendering and, over it, the labels (markers, step
// numbers, axes, the picked point). Mouse: left-drag orbits, right- or middle-drag pans, the
// wheel zooms, double-click picks a point (on a marker: names its object, as the context menu
// does), R resets. Without an X display it says so instead. A new scene is kept and built into the
// VTK scene only when a picture (or a pick) needs it, so a live stream's frames arriving faster
// than the view draws cost one cloud build per picture, not one per frame, and none while the
// dock is hidden; and a new scene is drawn no sooner than twice what the last one's build and
// picture took after it, so a stream leaves the GUI thread at least two thirds of its time for
// taking frames and showing their markers (bench live --window: 30 Hz, median 36 ms to the
// markers, the view following at 16 fps; with once what it took, 29 Hz, 59 ms, 24 fps).
#pragma once

#include "scene3d/offscreen_scene.h"

#include <QElapsedTimer>
#include <QImage>
#include <QTimer>
#include <QWidget>

#include <functional>
#include <memory>
#include <optional>

class QComboBox;
class QLabel;
class QToolButton;

namespace gw::ui {

class PlanFacet;
class SceneFacet;
class SettingsFacet;
class WorkspaceDialog;

// An object a scene change moved, as the 3D view marks it: a ring where it is now, its old place
// ghosted (dashed) and an arrow from there (base frame).
struct MovedMark3D {
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  QString label;
};

class SceneView : public QWidget {
  Q_OBJECT

 public:
  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;

  // Kept until the next picture; a camera reset asked for by any scene of a burst is kept too.
  void setGeometry3D(const document::SceneGeometry& geometry, const Eigen::Isometry3d& cameraToBase, bool resetCamera);
  // The same, with the geometry made by `make` only when it is built (so from the newest scene at
  // that time, and only once for a burst of calls).
  struct Geometry {
    document::SceneGeometry geometry;
    Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
  };
  void requestGeometry(std::function<Geometry()> make, bool resetCamera);
  void setColoring(document::CloudColoring coloring);
  document::CloudColoring coloring() const { return coloring_; }
  void setHighlight(std::optional<Eigen::Vector3d> point, int highlightedRow);
  // The arm (nullopt hides it) and the plan row it is on (nullopt: none), each drawn by one new
  // render that leaves the camera and the cloud as they are; both outlast setGeometry3D.
  void setArm(std::optional<document::ArmGlyph> arm);
  void setCurrentStep(std::optional<std::size_t> row);
  // The objects a re-plan's scene change moved (empty: none), drawn over the picture.
  void setMovedObjects(std::vector<MovedMark3D> moved);
  const std::vector<MovedMark3D>& movedObjects() const { return moved_; }
  const std::optional<document::ArmGlyph>& arm() const { return arm_; }
  std::optional<std::size_t> currentStep() const { return currentStep_; }
  void resetView();
  void orbit(double dxDeg, double dyDeg);  // as a mouse drag would
  std::optional<Eigen::Vector3d> pickAt(QPoint widgetPos);
  void clearPicked();  // a new frame: the point picked in the old one is gone
  const std::optional<Eigen::Vector3d>& picked() const { return picked_; }
  // Where a base-frame point shows in the last picture; nullopt when off it.
  std::optional<QPointF> widgetPosition(const Eigen::Vector3d& base) const;
  bool canRender() const { return scene_ != nullptr; }
  // The step and clearance of the path segment drawn there (within a few pixels), "" for none.
  QString segmentTextAt(QPoint widgetPos) const;

  // The VTK scene with any pending geometry built in; null without a display.
  const OffscreenScene* offscreen();
  int renders() const { return renders_; }  // pictures rendered so far
  // What the view draws, with any pending geometry made first.
  const document::SceneGeometry& shownGeometry();
  QSize sizeHint() const override { return {640, 480}; }

 signals:
  void pointPicked(const Eigen::Vector3d& base);
  // The operator asked to name object `objectIndex` (double click or context menu on its marker).
  void objectEditRequested(int objectIndex);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void contextMenuEvent(QContextMenuEvent* event) override;

 private:
  std::unique_ptr<OffscreenScene> scene_;
  document::SceneGeometry geometry_;
  Eigen::Isometry3d cameraToBase_ = Eigen::Isometry3d::Identity();
  document::CloudColoring coloring_ = document::CloudColoring::Rgb;
  std::optional<Eigen::Vector3d> picked_;
  int highlightedRow_ = -1;
  std::optional<document::ArmGlyph> arm_;
  std::optional<std::size_t> currentStep_;
  std::vector<MovedMark3D> moved_;
  int renders_ = 0;
  QImage frame_;
  bool dirty_ = true;
  bool geometryPending_ = false, resetPending_ = false;  // geometry_ not yet built into scene_
  std::function<Geometry()> makeGeometry_;             // set: what geometry_ is to be, made on building
  QTimer geometryDue_;          // when the pending geometry may be drawn
  QElapsedTimer sinceBuilt_;    // since geometry was last built and drawn
  qint64 lastBuildCostMs_ = 0;  // what that build and its picture took
  QPoint lastMouse_;
  Qt::MouseButton dragButton_ = Qt::NoButton;

  void rebuild(bool resetCamera);
  void buildPendingGeometry();
  void renderIfDirty();
  void paintLabels(QPainter& p) const;
  int markerAt(QPoint widgetPos) const;  // the object whose marker sphere shows there, -1: none
};

// The 3D dock: colouring choice, reset and the workspace above the view, the picked point beside
// them; follows the workbench's scene, plan and step selection.
class ScenePanel : public QWidget {
  Q_OBJECT

 public:
  // Shows the scene (its objects named from the view), the plan and its selected step, and the arm
  // as the plan executes.
  ScenePanel(SceneFacet& scene, const PlanFacet& plan, QWidget* parent = nullptr);
  // The same with the "Workspace..." button, which edits the settings' workspace box.
  ScenePanel(SceneFacet& scene, const PlanFacet& plan, SettingsFacet& settings, QWidget* parent = nullptr);
  SceneView& view() { return *view_; }
  // Opens the workspace dialog (`beforeExec` sees it first, for tests); true when the workspace
  // setting changed, so that the frame is perceived again and the amber box follows.
  bool editWorkspace(const std::function<void(WorkspaceDialog&)>& beforeExec = {});

 private:
  ScenePanel(SceneFacet& scene, const PlanFacet& plan, SettingsFacet* settings, QWidget* parent);
  SceneFacet& scene_;
  const PlanFacet& plan_;
  SettingsFacet* settings_;
  SceneView* view_;
  QComboBox* coloring_;
  QToolButton* workspace_;
  QLabel* picked_;

  void follow(bool resetCamera);
};

}  // namespace gw::ui
