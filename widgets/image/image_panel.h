// The image dock: the layer toggles and heatmap opacity above the image view, the hover readout
// (3D point in camera and base frame, C and H1..H4) below it. Follows the workbench's scene.
#pragma once

#include "image/image_view.h"

#include <QWidget>

class QCheckBox;
class QLabel;
class QSlider;

namespace gw::ui {

class Workbench;

class ImagePanel : public QWidget {
  Q_OBJECT

 public:
  explicit ImagePanel(Workbench& workbench, QWidget* parent = nullptr);
  ImageView& view() { return *view_; }
  QCheckBox& heatmapToggle() { return *heatmap_; }
  QSlider& opacitySlider() { return *opacity_; }
  QString readoutText() const;

 private:
  Workbench& workbench_;
  ImageView* view_;
  QCheckBox *heatmap_, *masks_, *markers_, *depth_, *rois_;
  QSlider* opacity_;
  QLabel* readout_;

  void applyLayers();
  void followScene();
  void followSelection(int row);
};

}  // namespace gw::ui
