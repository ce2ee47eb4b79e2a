#include "layout/dock_layout.h"

#include <QMainWindow>

namespace gw::ui {

void saveWindowLayout(QSettings& store, const QMainWindow& window, int version) {
  store.beginGroup(QStringLiteral("window"));
  store.setValue(QStringLiteral("layout_version"), version);
  store.setValue(QStringLiteral("geometry"), window.saveGeometry());
  store.setValue(QStringLiteral("state"), window.saveState(version));
  store.endGroup();
  store.sync();
}

bool restoreWindowLayout(QSettings& store, QMainWindow& window, int version) {
  store.beginGroup(QStringLiteral("window"));
  const bool sameDocks = store.value(QStringLiteral("layout_version")).toInt() == version;
  const QByteArray geometry = store.value(QStringLiteral("geometry")).toByteArray();
  const QByteArray state = store.value(QStringLiteral("state")).toByteArray();
  store.endGroup();
  if (!sameDocks || state.isEmpty()) return false;
  if (!geometry.isEmpty()) window.restoreGeometry(geometry);
  return window.restoreState(state, version);
}

}  // namespace gw::ui
