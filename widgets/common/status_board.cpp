#include "common/status_board.h"

#include <QHBoxLayout>
#include <QLabel>

namespace gw::ui {

QColor healthColor(document::Health h) {
  switch (h) {
    case document::Health::Ok: return QColor(46, 125, 50);
    case document::Health::Warn: return QColor(239, 108, 0);
    case document::Health::Error: return QColor(198, 40, 40);
  }
  return {};
}

StatusBoard::StatusBoard(StatusOf statusOf, QWidget* parent) : QWidget(parent), statusOf_(std::move(statusOf)) {
  auto* l = new QHBoxLayout(this);
  l->setContentsMargins(0, 0, 0, 0);
  for (int i = 0; i < document::kComponentCount; ++i) {
    auto* label = new QLabel(this);
    label->setObjectName(QStringLiteral("status%1").arg(QString::fromLatin1(document::componentName(static_cast<document::Component>(i)))));
    label->setTextFormat(Qt::RichText);
    label->setMaximumWidth(360);
    labels_[static_cast<std::size_t>(i)] = label;
    l->addWidget(label);
    showStatus(static_cast<document::Component>(i));
  }
}

void StatusBoard::showStatus(document::Component c) {
  const document::ComponentStatus s = statusOf_(c);
  QLabel* label = labels_[static_cast<std::size_t>(c)];
  const QString reason = label->fontMetrics().elidedText(s.reason, Qt::ElideRight, 240);
  label->setText(QStringLiteral("<span style=\"color:%1\">&#9679;</span> <b>%2</b> %3: %4")
                     .arg(healthColor(s.health).name(), QString::fromLatin1(document::componentName(c)),
                          QString::fromLatin1(document::healthName(s.health)), reason.toHtmlEscaped()));
  label->setToolTip(s.reason);
}

QString StatusBoard::text(document::Component c) const {
  const document::ComponentStatus s = statusOf_(c);
  return QStringLiteral("%1 %2: %3").arg(QString::fromLatin1(document::componentName(c)), QString::fromLatin1(document::healthName(s.health)), s.reason);
}

}  // namespace gw::ui
