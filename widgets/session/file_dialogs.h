// Where the workbench's file dialogs open and what they offer: the folder last used for each
// kind of file (inputs, sessions, evaluation cases), kept in the user's settings, else the home
// folder; and filters by format, every openable input first, never only "All files".
#pragma once

#include <QString>

namespace gw::ui {

// `kind`: "inputs", "sessions", "cases".
QString dialogFolder(const QString& kind);
// The file or folder the operator chose: its folder is where the next dialog of `kind` opens.
void rememberDialogFolder(const QString& kind, const QString& chosen);

QString inputFileFilter();    // "Inputs (...);;Scene files (*.json);;Point clouds (*.pcd);;..."
QString sessionFileFilter();  // "Groundwork sessions (*.gwsession.json);;JSON (*.json)"

}  // namespace gw::ui
