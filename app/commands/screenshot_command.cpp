// groundwork screenshot: renders the whole workbench window with an input loaded (and, with a
// task, the supervision loop run to its end) into a PNG, without a screen. The 3D view needs an
// X display for VTK (run under xvfb-run); Qt itself draws offscreen.
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/window_options.h"

#include "core/files.h"
#include "scene3d/offscreen_scene.h"
#include "window/main_window.h"

#include <QApplication>
#include <QFileInfo>
#include <QImage>
#include <QRegularExpression>

#include <algorithm>
#include <cstdio>
#include <optional>

namespace gw::app {
namespace {

std::optional<QSize> parseSize(const QString& text) {
  const auto m = QRegularExpression(QStringLiteral("^(\\d{2,5})x(\\d{2,5})$")).match(text.trimmed());
  if (!m.hasMatch()) return std::nullopt;
  const QSize size(m.captured(1).toInt(), m.captured(2).toInt());
  if (size.width() < 320 || size.height() < 240 || size.width() > 7680 || size.height() > 4320) return std::nullopt;
  return size;
}

}  // namespace

int runScreenshot(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  QCommandLineParser p;
  addWindowOptions(p);
  p.addOptions({
      {"scene", "What to open: a scene description, an organized PCD, a KITTI frame folder.", "FILE"},
      {"size", "Window size in pixels (default 1600x1000).", "WxH", "1600x1000"},
      {"out", "The PNG to write.", "FILE"},
      {"timeout", "Seconds allowed for perception and the loop (default 300).", "S", "300"},
      {"execute-for", "After the loop, approve every step as the operator would, send the plan "
                      "to the simulated arm and run it this many simulated seconds.", "S"},
  });
  if (auto code = parseOrExit(p, app.arguments(),
                              "Renders the workbench window with FILE opened (and, with --task, the loop run to "
                              "its end) into --out. Run under xvfb-run for the 3D view."))
    return *code;
  if (!p.isSet("scene")) return usage("--scene FILE is required");
  if (!p.isSet("out")) return usage("--out FILE.png is required");
  const auto size = parseSize(p.value("size"));
  if (!size) return usage("--size: expected WxH between 320x240 and 7680x4320, e.g. 1600x1000");
  // In whole milliseconds for the wait: "inf" or 1e300 seconds would not fit an int.
  const auto timeout = number(p, "timeout", 0.001, 86400);
  if (!timeout) return usage(timeout.error());
  const int timeoutMs = static_cast<int>(*timeout * 1000);

  MainWindow window(false);
  if (auto st = applyWindowOptions(p, window); !st) return usage(st.error());
  window.resize(*size);
  window.show();
  if (!ui::renderingAvailable())
    std::fprintf(stderr, "groundwork screenshot: no X display: the 3D view stays empty (use xvfb-run)\n");
  ui::Workbench& wb = window.workbench();
  const auto sensorReason = [&wb] { return wb.statuses().status(document::Component::Sensor).reason.toStdString(); };
  if (!wb.input().open({p.value("scene")})) return fail(sensorReason());
  if (!wb.waitUntilIdle(timeoutMs)) return fail("perception took longer than --timeout");
  if (!wb.scene().current()) return fail(sensorReason());
  if (p.isSet("task")) {
    if (!wb.loop().run(p.value("task"))) return fail("the loop could not start on " + opt(p, "scene"));
    if (!wb.waitUntilIdle(timeoutMs)) return fail("the loop took longer than --timeout");
  }
  if (p.isSet("execute-for")) {
    const auto seconds = number(p, "execute-for", 0, 3600);
    if (!seconds) return usage(seconds.error());
    if (wb.execution().target().kind != document::RobotTarget::Kind::Simulated)
      return usage("--execute-for runs the simulated arm only");
    if (!wb.plan().approveAll()) return fail("the plan could not be sent: " + wb.plan().draft().sendBlocker());
    if (const Status sent = wb.plan().send(); !sent) return fail("the plan could not be sent: " + sent.error());
    for (double t = 0; t < *seconds; t += 0.05) wb.execution().advanceSimulation(std::min(0.05, *seconds - t));
  }
  QApplication::processEvents();
  const QImage shot = window.grab().toImage();
  const QString out = p.value("out");
  // Its folder is made as perceive and calibrate make theirs, so `--out out/workbench.png` works
  // in a fresh clone.
  if (const Status folder = ensureDirectory(QFileInfo(out).absolutePath().toStdString()); !folder)
    return fail(folder.error());
  if (shot.isNull() || !shot.save(out, "PNG")) return fail(out.toStdString() + ": cannot write the PNG");
  std::printf("%s: %dx%d, %s\n", qPrintable(out), shot.width(), shot.height(),
              qPrintable(wb.loop().dialogue().outcome().empty()
                             ? QStringLiteral("no loop run")
                             : QString::fromStdString("loop " + wb.loop().dialogue().outcome())));
  return 0;
}

}  // namespace gw::app
