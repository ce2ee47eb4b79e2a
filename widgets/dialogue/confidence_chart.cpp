#include "dialogue/confidence_chart.h"

#include <QChart>
#include <QChartView>
#include <QLineSeries>
#include <QScatterSeries>
#include <QValueAxis>
#include <QVBoxLayout>

#include <algorithm>

namespace gw::ui {

ConfidenceChart::ConfidenceChart(QWidget* parent) : QWidget(parent) {
  auto* chart = new QChart;
  chart->setTitle(tr("Confidence per iteration"));
  chart->legend()->setVisible(false);
  chart->setMargins(QMargins(2, 2, 2, 2));
  line_ = new QLineSeries(chart);
  dots_ = new QScatterSeries(chart);
  dots_->setMarkerSize(8);
  tau_ = new QLineSeries(chart);
  QPen dashed(QColor(120, 120, 120));
  dashed.setStyle(Qt::DashLine);
  tau_->setPen(dashed);
  for (QAbstractSeries* s : std::initializer_list<QAbstractSeries*>{line_, dots_, tau_}) chart->addSeries(s);
  x_ = new QValueAxis(chart);
  x_->setTitleText(tr("iteration"));
  x_->setLabelFormat(QStringLiteral("%d"));
  y_ = new QValueAxis(chart);
  y_->setRange(0, 1);
  y_->setTickCount(3);
  chart->addAxis(x_, Qt::AlignBottom);
  chart->addAxis(y_, Qt::AlignLeft);
  for (QAbstractSeries* s : std::initializer_list<QAbstractSeries*>{line_, dots_, tau_}) {
    s->attachAxis(x_);
    s->attachAxis(y_);
  }
  view_ = new QChartView(chart, this);
  view_->setRenderHint(QPainter::Antialiasing);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(view_);
  setMinimumHeight(140);
  setSeries({}, 0.8, 5);
}

void ConfidenceChart::setSeries(const std::vector<std::pair<int, double>>& points, double tau, int maxIterations) {
  QList<QPointF> list;
  int last = 1;
  for (const auto& [iteration, confidence] : points) {
    list.append(QPointF(iteration, std::clamp(confidence, 0.0, 1.0)));
    last = std::max(last, iteration);
  }
  line_->replace(list);
  dots_->replace(list);
  const int xmax = std::max({last, maxIterations, 2});
  tau_->replace(QList<QPointF>{QPointF(1, tau), QPointF(xmax, tau)});
  x_->setRange(1, xmax);
  x_->setTickCount(std::min(xmax, 10));
}

int ConfidenceChart::pointCount() const { return static_cast<int>(line_->count()); }

}  // namespace gw::ui
