// Options that `gui` and `screenshot` share: the task, the model backend and model, strategy.
#pragma once

#include "core/result.h"

#include <QCommandLineParser>

namespace gw::app {

class MainWindow;

void addWindowOptions(QCommandLineParser& parser);
// Puts the options into the window's workbench and task bar; a bad value is a usage error.
Status applyWindowOptions(const QCommandLineParser& parser, MainWindow& window);

}  // namespace gw::app
