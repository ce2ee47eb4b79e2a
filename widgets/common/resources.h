// The workbench's icons, read from the resources that gw_session compiles in (session/resources.h).
#pragma once

#include "session/resources.h"

#include <QIcon>
#include <QString>

namespace gw::ui {

QIcon icon(const QString& name);  // ":/groundwork/icons/<name>.svg"

}  // namespace gw::ui
