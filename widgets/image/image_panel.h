// The image dock: the layer toggles and heatmap opacity above the image view, the hover readout
// (3D point in camera and base frame, C and H1..H4) below it, two lines high and as wide as the
// dock, so that it never resizes the dock; it clears when the mouse leaves the image. Follows the workbench's scene.
#pragma once

#include "image/image_view.h"

#include <QWidget>

class QCheckBox;
class QLabel;
class QSlider;

namespace gw::ui {

class LoopFacet;
class PlanFacet;
class SceneFacet;

class ImagePanel : public QWidget {
  Q_OBJECT

 public:
  // Shows the scene and lets the operator move its markers and name its objects; shows the loop's
  // regions of interest and highlights the selected step's object.
  ImagePanel(SceneFacet& scene, const LoopFacet& loop, const PlanFacet& plan, QWidget* parent = nullptr);
  ImageView& view() { return *view_; }
  QCheckBox& heatmapToggle() { return *heatmap_; }
  QSlider& opacitySlider() { return *opacity_; }
  QCheckBox& noDepthToggle() { return *noDepth_; }
  QCheckBox& sensorToggle() { return *sensors_; }
  QCheckBox& depthToggle() { return *depth_; }
  QCheckBox& roiToggle() { return *rois_; }
  QString readoutText() const;
  QLabel& readout() { return *readout_; }

 private:
  SceneFacet& scene_;
  const LoopFacet& loop_;
  const PlanFacet& plan_;
  ImageView* view_;
  QCheckBox *heatmap_, *masks_, *markers_, *depth_, *rois_, *noDepth_, *sensors_;
  QLabel* opacityLabel_;
  QSlider* opacity_;
  QLabel* readout_;

  void applyLayers();
  void showReadout(const QString& text);
  void followScene();
  void followSelection(int row);
  void followReplan();  // the re-plan's moved objects, ringed
};

}  // namespace gw::ui
