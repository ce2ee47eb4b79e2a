#include "support/groundwork_process.h"

#include <QProcess>

#include <filesystem>

namespace gw::test {

Run groundwork(const QStringList& args, int timeoutMs) {
  QProcess p;
  p.start(QStringLiteral(GW_GROUNDWORK_BIN), args);
  if (!p.waitForFinished(timeoutMs)) p.kill();
  p.waitForFinished(5000);
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1,
          QString::fromLocal8Bit(p.readAllStandardOutput()),
          QString::fromLocal8Bit(p.readAllStandardError())};
}

QString dataPath(const char* relative) { return QStringLiteral(GW_DATA_DIR) + "/" + relative; }

QString tmpPath(const QString& name) {
  std::filesystem::create_directories(GW_TEST_TMP);
  return QStringLiteral(GW_TEST_TMP) + "/" + name;
}

QString sourcePath(const char* relative) {
  return QStringLiteral(GW_SOURCE_DIR) + "/" + relative;
}

}  // namespace gw::test
