// The supervisor's confidence across the loop's iterations (Qt Charts), with the acceptance
// threshold tau as a dashed line.
#pragma once

#include <QWidget>

#include <utility>
#include <vector>

class QChartView;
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

 private:
  QChartView* view_;
  QLineSeries *line_, *tau_;
  QScatterSeries* dots_;
  QValueAxis *x_, *y_;
};

}  // namespace gw::ui
