// The workbench's settings as panels see them: read them, or replace them as a whole. Replacing
// them applies them (robot target, model status, verifier, and a new perception of the frame
// when the confidence weights changed) in Workbench, the one place that does.
// An interface: the Workbench implements it (workbench_facets.h); a panel's test may give a fake.
#pragma once

#include "session/workbench_settings.h"

#include <QObject>

namespace gw::ui {

class SettingsFacet : public QObject {
  Q_OBJECT

 public:
  virtual const WorkbenchSettings& get() const = 0;
  virtual void set(const WorkbenchSettings& settings) = 0;

 protected:
  explicit SettingsFacet(QObject* parent = nullptr) : QObject(parent) {}
};

}  // namespace gw::ui
