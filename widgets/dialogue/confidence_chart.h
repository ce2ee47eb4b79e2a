// The supervisor's plan confidence across the loop's iterations (Qt Charts), with the acceptance
// threshold tau as a labelled dashed line. (Not the measurement confidence C of the markers.)
#pragma once

#include <QRectF>
#include <QWidget>

#include <utility>
#include <vector>

class QChartView;
class QGraphicsSimpleTextItem;
class QLineSeries;
class QScatterSeries;
class QValueAxis;

namespace gw::ui {

class ConfidenceChart : public QWidget {
  Q_OBJECT

 public:
  explicit ConfidenceChart(QWidget* parent = nullptr);
  void setSeries(const std::vector<std::pair<int, double>>& points, double tau, int maxIterations);
  int pointCount() const;
  // For tests: the threshold's label, where point i and the label are drawn, the plot's area
  // (chart coordinates).
  QString thresholdLabel() const;
  QPointF pointPosition(int i) const;
  QRectF plotArea() const;
  QRectF thresholdLabelRect() const;

 private:
  QChartView* view_ = nullptr;
  QGraphicsSimpleTextItem* tauLabel_;
  double tauValue_ = 0.8;
  void placeTauLabel();
  QLineSeries *line_, *tau_;
  QScatterSeries* dots_;
  QValueAxis *x_, *y_;
};

}  // namespace gw::ui
