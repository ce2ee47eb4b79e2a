// The workbench's component statuses as panels see them: Ok / Warn / Error with a reason for the
// sensor, the model, the supervisor and the robot, whether perception or the loop is busy, and
// the one-line messages (refusals, warnings) meant for the status bar.
// An interface: the Workbench implements it (workbench_facets.h); a panel's test may give a fake.
#pragma once

#include "document/health.h"

#include <QObject>

namespace gw::ui {

class StatusFacet : public QObject {
  Q_OBJECT

 public:
  virtual document::ComponentStatus status(document::Component c) const = 0;

 signals:
  void statusChanged(gw::document::Component component);
  void busyChanged(bool busy);  // perception or the loop started or ended
  void message(const QString& text);

 protected:
  explicit StatusFacet(QObject* parent = nullptr) : QObject(parent) {}
};

}  // namespace gw::ui
