#include "common/resources.h"

namespace gw::ui {

QIcon icon(const QString& name) {
  initResources();
  return QIcon(QStringLiteral(":/groundwork/icons/%1.svg").arg(name));
}

}  // namespace gw::ui
