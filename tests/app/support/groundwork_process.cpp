#include "support/groundwork_process.h"
#include "support/scratch.h"

#include <QProcess>

#include <filesystem>
#include <fstream>

namespace gw::test {

Run groundwork(const QStringList& args, int timeoutMs) { return groundworkWith({}, args, timeoutMs); }

QString approveAsAlice(const QString& plan, const QString& scene, const QString& task, const QString& configDir,
                       const QStringList& extra) {
  static int approvals = 0;
  const QString out = tmpPath(QString("approval_%1.json").arg(++approvals));
  const Run r = groundwork(QStringList{"approve", "--plan", plan, "--scene", scene, "--task", task, "--operator", "alice",
                                       "--out", out, "--config-dir", configDir} +
                           extra);
  if (r.exitCode != 0) qWarning("%s", qPrintable(r.out + r.err));
  return r.exitCode == 0 ? out : QString();
}

Run groundworkWith(const QStringList& environment, const QStringList& args, int timeoutMs) {
  QProcess p;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  for (const QString& entry : environment) {
    const int eq = entry.indexOf(QLatin1Char('='));
    env.insert(entry.left(eq), entry.mid(eq + 1));
  }
  p.setProcessEnvironment(env);
  p.start(QStringLiteral(GW_GROUNDWORK_BIN), args);
  if (!p.waitForFinished(timeoutMs)) p.kill();
  p.waitForFinished(5000);
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1,
          QString::fromLocal8Bit(p.readAllStandardOutput()),
          QString::fromLocal8Bit(p.readAllStandardError())};
}

QString dataPath(const char* relative) { return QStringLiteral(GW_DATA_DIR) + "/" + relative; }

QString tmpPath(const QString& name) {
  const std::string dir = scratchRoot();
  std::filesystem::create_directories(dir);
  return QString::fromStdString(dir) + "/" + name;
}

QString sourcePath(const char* relative) {
  return QStringLiteral(GW_SOURCE_DIR) + "/" + relative;
}

nlohmann::json readJson(const QString& path) {
  std::ifstream in(path.toStdString());
  return nlohmann::json::parse(in, nullptr, false);
}

void writeJson(const QString& path, const nlohmann::json& value) {
  std::ofstream(path.toStdString()) << value.dump(2);
}

}  // namespace gw::test
