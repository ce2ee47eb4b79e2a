// A parsed action's parameters as the tables show them, each number with its unit: "'mug', 5 N",
// "[0.45, 0.10, 0.30] m, speed 0.1 m/s", "yaw 90°". Shown only: editing keeps the plan's own text.
#pragma once

#include "plan/action.h"

#include <QString>

namespace gw::ui {

QString parametersWithUnits(const plan::Action& action);

}  // namespace gw::ui
