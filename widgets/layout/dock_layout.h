// Saves and restores a main window's geometry and dock layout in QSettings. A layout stored for
// another set of docks (another version number) is ignored rather than half applied.
#pragma once

#include <QSettings>

class QMainWindow;

namespace gw::ui {

void saveWindowLayout(QSettings& store, const QMainWindow& window, int version);
// False when nothing usable was stored (the window keeps its default layout).
bool restoreWindowLayout(QSettings& store, QMainWindow& window, int version);

}  // namespace gw::ui
