// The image view: the RGB frame with toggled overlays (confidence heatmap with its opacity and
// colour bar, object masks, markers with labels, depth / LiDAR points coloured by depth, the
// VLM's regions of interest), zoom and pan, a hover readout, marker dragging, and naming an
// object from its marker (double click or the context menu).
#pragma once

#include "loop/roi.h"
#include "document/scene_state.h"

#include <QImage>
#include <QPointF>
#include <QWidget>

#include <array>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace gw::ui {

struct ImageLayers {
  bool heatmap = false;
  double heatmapOpacity = 0.6;
  bool masks = true;
  bool markers = true;
  bool depthPoints = false;
  bool rois = true;
  // Pixels without a 3D point, in a neutral hatched grey (never a colour of the heatmap's scale),
  // with a legend entry; organized (RGB-D) frames only: a LiDAR scan leaves most pixels empty.
  bool noDepth = true;
  // Which sensor each pixel's point came from (RGB-D + LiDAR frames): document::sensorColour's.
  bool sensors = false;
};

// An object a scene change moved, as the image view marks it: a ring where it is now, its old
// place ghosted (dashed) and an arrow from there (image pixels).
struct MovedMark {
  QPointF from, to;
  QString label;  // "headphone moved 5.0 cm"
};

class ImageView : public QWidget {
  Q_OBJECT

 public:
  explicit ImageView(QWidget* parent = nullptr);

  void setScene(std::shared_ptr<const document::SceneState> scene);
  void setLayers(const ImageLayers& layers);
  const ImageLayers& layers() const { return layers_; }
  void setRegionsOfInterest(std::vector<loop::RoiPoint> rois);
  void setHighlightedObject(int objectIndex);
  // The objects a re-plan's scene change moved (empty: none shown).
  void setMovedObjects(std::vector<MovedMark> moved);
  const std::vector<MovedMark>& movedObjects() const { return moved_; }

  void fitToWindow();
  void zoomBy(double factor, QPointF aroundWidgetPos);
  double zoom() const { return scale_; }
  // Image pixel under a widget position, and back.
  QPointF toImage(QPointF widgetPos) const;
  QPointF toWidget(QPointF imagePos) const;

  QSize sizeHint() const override { return {640, 480}; }

 signals:
  void hovered(const gw::document::PixelReadout& readout);
  // The operator dropped object `objectIndex`'s marker on image pixel `pixel`.
  void markerMoved(int objectIndex, QPoint pixel);
  // The operator asked to name object `objectIndex` (double click or context menu on its marker).
  void objectEditRequested(int objectIndex);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void contextMenuEvent(QContextMenuEvent* event) override;
  void leaveEvent(QEvent* event) override;  // the hover readout clears

 private:
  std::shared_ptr<const document::SceneState> scene_;
  QImage base_, heat_, masks_, depth_, noDepth_, sensors_;
  // Overlays are made when a picture shows them, so scenes arriving faster than the view draws
  // (a live stream) cost one set of overlays per picture, and a hidden layer costs nothing.
  bool heatStale_ = true, masksStale_ = true, depthStale_ = true, noDepthStale_ = true, sensorsStale_ = true;
  std::array<int, 4> sensorPixels_{};  // per projection::PointSensor, of the sensor layer
  std::pair<double, double> depthRange_{0, 0};  // metres, of the depth points drawn
  int noDepthPixels_ = 0;
  ImageLayers layers_;
  std::vector<loop::RoiPoint> rois_;
  std::vector<MovedMark> moved_;
  int highlighted_ = -1;
  double scale_ = 1;
  QPointF offset_;       // widget position of image pixel (0, 0)'s corner
  bool userZoomed_ = false;
  bool panning_ = false;
  QPointF lastMouse_;
  int dragging_ = -1;    // the object whose marker is being dragged
  QPointF dragImagePos_;
  QPointF pressPos_;     // where the button went down: a click without a drag moves nothing

  int markerAt(QPointF widgetPos) const;  // the object whose marker is under the mouse, -1: none

  void rebuildLayers();
  void makeShownLayers();
  void paintMarkers(QPainter& p) const;
  void paintRois(QPainter& p) const;
  void paintColourBar(QPainter& p) const;
  void paintLegend(QPainter& p) const;
};

// The overlay images themselves, for tests and the 3D view's legend: ARGB32, frame size.
QImage confidenceOverlay(const document::SceneState& scene);
QImage maskOverlay(const document::SceneState& scene);
// `range`, when given, gets the nearest and farthest depth (camera z, metres) the colours span.
QImage depthOverlay(const document::SceneState& scene, int strideForOrganized = 6,
                    std::pair<double, double>* range = nullptr);
// The pixels without a 3D point in kNoDepthColour (a lighter hatch every few pixels); transparent
// elsewhere and for LiDAR frames. `count`, when given, gets how many pixels it covers.
QImage noDepthOverlay(const document::SceneState& scene, int* count = nullptr);
extern const QColor kNoDepthColour;
// Each pixel with a 3D point in its sensor's colour (document::sensorColour), opaque where a LiDAR
// point or one densified around LiDAR points lies, half transparent over the depth camera's; `counts`
// (optional) gets the pixels per projection::PointSensor.
QImage sensorOverlay(const document::SceneState& scene, std::array<int, 4>* counts = nullptr);
QColor maskColor(int label);

}  // namespace gw::ui
