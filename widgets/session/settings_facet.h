// The workbench's settings as panels see them: read them, or replace them as a whole. Replacing
// them applies them (robot target, model status, verifier, and a new perception of the frame
// when the confidence weights changed) in Workbench, the one place that does.
#pragma once

#include "session/workbench_settings.h"

#include <QObject>

namespace gw::ui {

class Workbench;

class SettingsFacet : public QObject {
  Q_OBJECT

 public:
  const WorkbenchSettings& get() const;
  void set(const WorkbenchSettings& settings);

 private:
  friend class Workbench;
  explicit SettingsFacet(Workbench& wb) : wb_(wb) {}
  Workbench& wb_;
};

}  // namespace gw::ui
