// The status bar's component lights: Ok / Warn / Error for the sensor source, the model server,
// the supervisor and the robot, each with its one-line reason (full text in the tooltip). It
// reads the statuses through a function and is told when one changed (showStatus), so it needs
// nothing of the Workbench that holds them.
#pragma once

#include "document/health.h"

#include <QWidget>

#include <array>
#include <functional>

class QLabel;

namespace gw::ui {

class StatusBoard : public QWidget {
  Q_OBJECT

 public:
  using StatusOf = std::function<document::ComponentStatus(document::Component)>;
  explicit StatusBoard(StatusOf statusOf, QWidget* parent = nullptr);
  QString text(document::Component c) const;  // "Sensor Ok: ..." as shown
  void showStatus(document::Component c);     // c's status changed

 private:
  StatusOf statusOf_;
  std::array<QLabel*, document::kComponentCount> labels_{};
};

QColor healthColor(document::Health h);

}  // namespace gw::ui
