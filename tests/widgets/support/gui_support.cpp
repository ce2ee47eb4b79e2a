#include "support/gui_support.h"
#include "support/scratch.h"

#include "scene3d/offscreen_scene.h"

#include <QDir>
#include <QFileInfo>
#include <QtTest/QtTest>

#include <cmath>
#include <cstdlib>

namespace gw::test {

QString sampleScene() { return QStringLiteral(GW_SOURCE_DIR "/resources/samples/mug_scene.json"); }

QString dataFile(const char* relative) { return QStringLiteral(GW_DATA_DIR "/") + QString::fromUtf8(relative); }

QString scratch(const QString& name) {
  const QString dir = QString::fromStdString(scratchRoot());
  QDir().mkpath(dir);
  const QString path = dir + QLatin1Char('/') + name;
  QDir().mkpath(QFileInfo(path).absolutePath());
  return path;
}

ui::WorkbenchSettings testSettings() {
  // The user's ledger of used approvals and operator keys: the test's own, never the real ones.
  qputenv("XDG_DATA_HOME", scratch(QStringLiteral("xdg_data")).toUtf8());
  qputenv("XDG_CONFIG_HOME", scratch(QStringLiteral("xdg_config")).toUtf8());
  ui::WorkbenchSettings s = ui::defaultSettings();
  s.vlm.kind = "offline";
  s.supervisorKind = "none";
  s.outboxFolder = scratch(QStringLiteral("outbox")).toStdString();
  s.archivePath = "";
  return s;
}

bool openAndWait(ui::Workbench& wb, const QStringList& paths, int timeoutMs) {
  if (!wb.input().open(paths)) return false;
  if (!wb.waitUntilIdle(timeoutMs)) return false;
  return wb.scene().current() != nullptr;
}

ImageDifference compareImages(const QImage& a0, const QImage& b0) {
  ImageDifference d;
  if (a0.size() != b0.size()) {
    d.sizeMatches = false;
    d.meanAbs = 255;
    d.changedShare = 1;
    return d;
  }
  const QImage a = a0.convertToFormat(QImage::Format_RGB32), b = b0.convertToFormat(QImage::Format_RGB32);
  double sum = 0;
  qint64 changed = 0;
  for (int y = 0; y < a.height(); ++y) {
    const auto* ra = reinterpret_cast<const QRgb*>(a.constScanLine(y));
    const auto* rb = reinterpret_cast<const QRgb*>(b.constScanLine(y));
    for (int x = 0; x < a.width(); ++x) {
      const int dr = std::abs(qRed(ra[x]) - qRed(rb[x])), dg = std::abs(qGreen(ra[x]) - qGreen(rb[x])),
                db = std::abs(qBlue(ra[x]) - qBlue(rb[x]));
      sum += dr + dg + db;
      if (std::max({dr, dg, db}) > 48) ++changed;
    }
  }
  const double pixels = static_cast<double>(a.width()) * a.height();
  d.meanAbs = sum / (3 * pixels);
  d.changedShare = changed / pixels;
  return d;
}

QString matchReference(const QImage& shot, const QString& name, double maxMeanAbs, double maxChangedShare) {
  shot.save(scratch(name + QStringLiteral(".png")));
  const QString ref = QStringLiteral(GW_SOURCE_DIR "/tests/widgets/references/") + name + QStringLiteral(".png");
  if (qEnvironmentVariable("GW_UPDATE_REFERENCES") == QLatin1String("1")) {
    if (!shot.save(ref)) return QStringLiteral("cannot write the reference ") + ref;
    return {};
  }
  QImage expected(ref);
  if (expected.isNull()) return QStringLiteral("no reference ") + ref + QStringLiteral(" (run with GW_UPDATE_REFERENCES=1)");
  const ImageDifference d = compareImages(shot, expected);
  if (!d.sizeMatches)
    return QStringLiteral("%1: size %2x%3, reference %4x%5")
        .arg(name).arg(shot.width()).arg(shot.height()).arg(expected.width()).arg(expected.height());
  if (d.meanAbs > maxMeanAbs || d.changedShare > maxChangedShare)
    return QStringLiteral("%1 differs from its reference: mean %2 (max %3), changed %4% (max %5%); see %6")
        .arg(name).arg(d.meanAbs, 0, 'f', 2).arg(maxMeanAbs).arg(d.changedShare * 100, 0, 'f', 2)
        .arg(maxChangedShare * 100).arg(scratch(name + QStringLiteral(".png")));
  return {};
}

bool displayAvailable() { return ui::renderingAvailable(); }

}  // namespace gw::test
