#include "dialogue/confidence_chart.h"

#include <QChart>
#include <QGraphicsSimpleTextItem>
#include <QChartView>
#include <QLineSeries>
#include <QScatterSeries>
#include <QValueAxis>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace gw::ui {

ConfidenceChart::ConfidenceChart(QWidget* parent) : QWidget(parent) {
  auto* chart = new QChart;
  chart->setTitle(tr("Plan confidence per iteration"));
  chart->legend()->setVisible(false);
  chart->setMargins(QMargins(2, 2, 2, 2));
  line_ = new QLineSeries(chart);
  dots_ = new QScatterSeries(chart);
  dots_->setMarkerSize(11);
  dots_->setColor(QColor(25, 118, 210));
  dots_->setBorderColor(Qt::white);
  line_->setPen(QPen(QColor(25, 118, 210), 2));
  tau_ = new QLineSeries(chart);
  QPen dashed(QColor(120, 120, 120));
  dashed.setStyle(Qt::DashLine);
  tau_->setPen(dashed);
  for (QAbstractSeries* s : std::initializer_list<QAbstractSeries*>{line_, dots_, tau_}) chart->addSeries(s);
  x_ = new QValueAxis(chart);
  x_->setTitleText(tr("iteration"));
  x_->setLabelFormat(QStringLiteral("%d"));
  // Half an iteration and a little confidence of room on every side, so that a lone first point
  // (iteration 1, often 1.00) sits inside the plot, not on its corner.
  x_->setTickType(QValueAxis::TicksDynamic);
  x_->setTickAnchor(1);
  x_->setTickInterval(1);
  y_ = new QValueAxis(chart);
  y_->setRange(-0.1, 1.15);
  y_->setTickType(QValueAxis::TicksDynamic);
  y_->setTickAnchor(0);
  y_->setTickInterval(0.5);
  y_->setLabelFormat(QStringLiteral("%.1f"));
  chart->addAxis(x_, Qt::AlignBottom);
  chart->addAxis(y_, Qt::AlignLeft);
  for (QAbstractSeries* s : std::initializer_list<QAbstractSeries*>{line_, dots_, tau_}) {
    s->attachAxis(x_);
    s->attachAxis(y_);
  }
  tauLabel_ = new QGraphicsSimpleTextItem(chart);
  tauLabel_->setBrush(QColor(90, 90, 90));
  QFont small = tauLabel_->font();
  small.setPointSizeF(small.pointSizeF() * 0.85);
  tauLabel_->setFont(small);
  connect(chart, &QChart::plotAreaChanged, this, [this] { placeTauLabel(); });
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
  tau_->replace(QList<QPointF>{QPointF(0.5, tau), QPointF(xmax + 0.5, tau)});
  x_->setRange(0.5, xmax + 0.5);
  x_->setTickInterval(xmax > 12 ? std::ceil(xmax / 10.0) : 1);
  tauValue_ = tau;
  tauLabel_->setText(tr("accept above τ = %1").arg(tau, 0, 'f', 2));
  placeTauLabel();
}

// Right-aligned just above the dashed line (below it when the line is near the top).
void ConfidenceChart::placeTauLabel() {
  QChart* chart = view_ ? view_->chart() : nullptr;
  if (!chart) return;
  const QRectF area = chart->plotArea();
  const QPointF at = chart->mapToPosition(QPointF(x_->max(), tauValue_), tau_);
  const QRectF text = tauLabel_->boundingRect();
  double y = at.y() - text.height() - 1;
  if (y < area.top()) y = at.y() + 2;
  tauLabel_->setPos(area.right() - text.width() - 4, y);
}

QString ConfidenceChart::thresholdLabel() const { return tauLabel_->text(); }
QPointF ConfidenceChart::pointPosition(int i) const {
  return view_->chart()->mapToPosition(line_->at(i), line_);
}
QRectF ConfidenceChart::plotArea() const { return view_->chart()->plotArea(); }
QRectF ConfidenceChart::thresholdLabelRect() const { return tauLabel_->sceneBoundingRect(); }

int ConfidenceChart::pointCount() const { return static_cast<int>(line_->count()); }

}  // namespace gw::ui
