// The workbench's component statuses as panels see them: Ok / Warn / Error with a reason for the
// sensor, the model, the supervisor and the robot, whether perception or the loop is busy, and
// the one-line messages (refusals, warnings) meant for the status bar.
#pragma once

#include "document/health.h"

#include <QObject>

namespace gw::ui {

class Workbench;

class StatusFacet : public QObject {
  Q_OBJECT

 public:
  document::ComponentStatus status(document::Component c) const;

 signals:
  void statusChanged(gw::document::Component component);
  void busyChanged(bool busy);  // perception or the loop started or ended
  void message(const QString& text);

 private:
  friend class Workbench;
  explicit StatusFacet(Workbench& wb) : wb_(wb) {}
  Workbench& wb_;
};

}  // namespace gw::ui
