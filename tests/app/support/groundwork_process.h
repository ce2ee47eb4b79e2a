// Runs the groundwork executable as a user would (QProcess), finds the shared test data, and
// reads and writes the JSON files the commands take and write.
#pragma once

#include <QString>
#include <QStringList>

#include <nlohmann/json.hpp>

namespace gw::test {

struct Run {
  int exitCode = -1;  // -1 when it crashed or did not end within the limit
  QString out, err;
};

Run groundwork(const QStringList& args, int timeoutMs = 120000);
// The same with variables set in its environment ("LC_ALL=de_DE.UTF-8", ...).
Run groundworkWith(const QStringList& environment, const QStringList& args, int timeoutMs = 120000);
// `groundwork approve` of `plan` on `scene` for `task`, by operator alice with the keys and the
// ledger under `configDir`, written to approval_N.json in the test's scratch folder (N counting
// up); `extra` goes after (--from-step K). Its path, or "" (and what it printed, as a warning)
// when it failed.
QString approveAsAlice(const QString& plan, const QString& scene, const QString& task, const QString& configDir,
                       const QStringList& extra = {});
QString dataPath(const char* relative);  // under ../shared/data
QString tmpPath(const QString& name);    // under this test's scratch folder
QString sourcePath(const char* relative);

// A JSON file's value; a discarded value (is_discarded()) when it is missing or not JSON.
nlohmann::json readJson(const QString& path);
void writeJson(const QString& path, const nlohmann::json& value);  // indented by 2

}  // namespace gw::test
