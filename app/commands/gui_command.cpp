// groundwork gui: the operator workbench. Opens FILE (a scene, a PCD, a KITTI frame folder, or
// an RGB-D pair) when given, and with --run starts the loop once the frame is perceived.
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/window_options.h"
#include "perception/perception.h"

#include "window/main_window.h"

#include <QApplication>
#include <QFile>
#include <QMessageBox>
#include <QMetaObject>

#include <cstdio>
#include <memory>

namespace gw::app {

int runGui(int argc, char** argv) {
  (void)perception::retainFreedMemoryForStreams();  // the workbench perceives frame after frame of a stream
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("groundwork"));
  QApplication::setApplicationName(QStringLiteral("groundwork"));
  QCommandLineParser p;
  addWindowOptions(p);
  p.addOption({"run", "Run the loop on the task as soon as the input is perceived."});
  p.addOption({"recover", "When the last session ended in a crash, restore its autosaved session: yes, no or ask "
                          "(default ask).", "ANSWER", "ask"});
  p.addPositionalArgument(QStringLiteral("FILE"), QStringLiteral("What to open (one file, or an RGB-D pair)."),
                          QStringLiteral("[FILE...]"));
  p.setApplicationDescription(QStringLiteral("The Groundwork operator workbench."));
  p.addHelpOption();
  if (!p.parse(app.arguments())) return usage(p.errorText().toStdString());
  if (p.isSet(QStringLiteral("help"))) {
    std::printf("%s", qPrintable(p.helpText()));
    return 0;
  }
  if (p.positionalArguments().size() > 2) return usage("open one file, or two for an RGB-D pair");
  if (p.isSet("run") && !p.isSet("task") && p.positionalArguments().isEmpty())
    return usage("--run needs something to open and a task");

  const QString recover = p.value("recover");
  if (recover != "yes" && recover != "no" && recover != "ask") return usage("--recover: yes, no or ask");

  MainWindow window(true);
  if (auto st = applyWindowOptions(p, window); !st) return usage(st.error());
  window.show();
  ui::Workbench& wb = window.workbench();
  // A recovery file left behind is a crash's (a clean end removes it): offer it before anything
  // else is opened, then autosave this session to it.
  const QString recovery = ui::Workbench::defaultRecoveryPath();
  bool restoring = false;
  if (QFile::exists(recovery)) {
    const bool yes = recover == "yes" ||
                     (recover == "ask" &&
                      QMessageBox::question(&window, QObject::tr("Restore the last session?"),
                                            QObject::tr("Groundwork did not end cleanly last time. Restore the session "
                                                        "it saved (task, plan and its edits, marker moves and names)? "
                                                        "Its approvals are not restored.")) == QMessageBox::Yes);
    if (yes) {
      if (auto st = wb.restoreRecovery(recovery); !st) {
        std::fprintf(stderr, "groundwork gui: the autosaved session could not be restored: %s\n", st.error().c_str());
      } else {
        restoring = true;
        auto once = std::make_shared<QMetaObject::Connection>();
        *once = QObject::connect(&wb.scene(), &ui::SceneFacet::sceneChanged, &wb, [&wb, once, recovery](bool newFrame) {
          if (!newFrame) return;
          QObject::disconnect(*once);
          std::fprintf(stderr, "groundwork gui: restored the session saved in %s: task '%s', %zu plan step(s)\n",
                       qPrintable(recovery), qPrintable(wb.loop().task()), wb.plan().draft().size());
          std::fflush(stderr);
        });
      }
    }
  }
  wb.enableRecovery(recovery);
  if (!restoring && !p.positionalArguments().isEmpty()) {
    if (p.isSet("run")) {
      auto once = std::make_shared<QMetaObject::Connection>();
      *once = QObject::connect(&wb.scene(), &ui::SceneFacet::sceneChanged, &wb, [&wb, once](bool newFrame) {
        if (!newFrame) return;
        QObject::disconnect(*once);
        (void)wb.loop().run(wb.loop().task());  // a refusal is shown in the status bar
      });
    }
    (void)wb.input().open(p.positionalArguments());  // a refusal is shown in the status bar
  }
  return QApplication::exec();
}

}  // namespace gw::app
