// Ok / Warn / Error per component of the workbench (sensor source, model server, supervisor,
// robot), each with a one-line reason: what the status bar shows.
#pragma once

#include <QMetaType>
#include <QString>

namespace gw::document {

enum class Component { Sensor = 0, Model = 1, Supervisor = 2, Robot = 3 };
constexpr int kComponentCount = 4;
enum class Health { Ok, Warn, Error };

struct ComponentStatus {
  Health health = Health::Warn;
  QString reason;
};

inline const char* componentName(Component c) {
  switch (c) {
    case Component::Sensor: return "Sensor";
    case Component::Model: return "Model";
    case Component::Supervisor: return "Supervisor";
    case Component::Robot: return "Robot";
  }
  return "";
}

inline const char* healthName(Health h) {
  switch (h) {
    case Health::Ok: return "Ok";
    case Health::Warn: return "Warn";
    case Health::Error: return "Error";
  }
  return "";
}

}  // namespace gw::document
