#include "support/rosbridge_execute.h"

#include "rosbridge/rosbridge_client.h"

#include <QProcess>
#include <QtTest>

namespace gw::test {

Run executeOnRosbridge(RosbridgeTestServer& server, const QStringList& args, std::vector<nlohmann::json>& statuses,
                       int settleMs) {
  rosbridge::RosbridgeClient watcher;
  QObject::connect(&watcher, &rosbridge::RosbridgeClient::topicMessage, &watcher,
                   [&](const QString& topic, const nlohmann::json& msg) {
                     if (topic != QStringLiteral("/groundwork/status")) return;
                     const auto j = nlohmann::json::parse(msg.value("data", ""), nullptr, false);
                     if (j.is_object()) statuses.push_back(j);
                   });
  watcher.subscribe("/groundwork/status", "std_msgs/String");
  watcher.connectTo(server.url());
  if (!QTest::qWaitFor([&] { return watcher.isConnected() && server.isSubscribed("/groundwork/status"); }, 10000))
    return Run{};
  QProcess p;
  p.start(QStringLiteral(GW_GROUNDWORK_BIN),
          args + QStringList{"--robot", "rosbridge", "--url", server.url().toString(), "--timeout", "60"});
  const bool ended = QTest::qWaitFor([&] { return p.state() == QProcess::NotRunning; }, 120000);
  if (!ended) p.kill(), p.waitForFinished(5000);
  QTest::qWait(settleMs);
  watcher.disconnectFromServer();
  return {ended && p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1,
          QString::fromLocal8Bit(p.readAllStandardOutput()), QString::fromLocal8Bit(p.readAllStandardError())};
}

}  // namespace gw::test
