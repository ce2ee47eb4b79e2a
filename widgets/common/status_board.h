// The status bar's component lights: Ok / Warn / Error for the sensor source, the model server,
// the supervisor and the robot, each with its one-line reason (full text in the tooltip).
#pragma once

#include "document/health.h"

#include <QWidget>

#include <array>

class QLabel;

namespace gw::ui {

class Workbench;

class StatusBoard : public QWidget {
  Q_OBJECT

 public:
  explicit StatusBoard(Workbench& workbench, QWidget* parent = nullptr);
  QString text(document::Component c) const;  // "Sensor Ok: ..." as shown

 private:
  Workbench& workbench_;
  std::array<QLabel*, document::kComponentCount> labels_{};

  void showStatus(document::Component c);
};

QColor healthColor(document::Health h);

}  // namespace gw::ui
