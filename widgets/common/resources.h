// The compiled-in resources of the workbench (icons, default settings): a static library's
// resources need an explicit first registration before anything reads ":/groundwork/...".
#pragma once

#include <QIcon>
#include <QString>

namespace gw::ui {

void initResources();                 // idempotent
QIcon icon(const QString& name);      // ":/groundwork/icons/<name>.svg"

}  // namespace gw::ui
