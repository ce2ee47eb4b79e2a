#include "support/peers.h"

#include <QDir>
#include <QFileInfo>
#include <QStandardPaths>
#include <QThread>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace gw::test {

std::string peersDir() {
  const QByteArray env = qgetenv("GW_TEST_PEERS_DIR");
  if (!env.isEmpty()) return env.toStdString();
  return std::string(GW_SOURCE_DIR) + "/build-peers";
}

std::string nodeExecutable() { return QStandardPaths::findExecutable(QStringLiteral("node")).toStdString(); }

std::string missingPeer(const std::string& package) {
  if (nodeExecutable().empty()) return "node is not on PATH (apt-get install nodejs)";
  const std::string manifest = peersDir() + "/node_modules/" + package + "/package.json";
  if (!QFileInfo::exists(QString::fromStdString(manifest)))
    return package + " is not installed in " + peersDir() + " (run scripts/install-test-peers.sh)";
  return {};
}

std::string extractOpenApiSchema(const std::string& name, const std::string& outDir, std::string& error) {
  QDir().mkpath(QString::fromStdString(outDir));
  const std::string out = outDir + "/" + name + ".schema.json";  // rewritten each run: the spec may change
  QProcess node;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("NODE_PATH", QString::fromStdString(peersDir() + "/node_modules"));
  node.setProcessEnvironment(env);
  node.setProcessChannelMode(QProcess::MergedChannels);
  node.start(QString::fromStdString(nodeExecutable()),
             {QString::fromStdString(std::string(GW_SOURCE_DIR) + "/tests/models/support/extract_openapi_schema.js"),
              QString::fromStdString(std::string(GW_SPEC_DIR) + "/openai-openapi.yaml"), QString::fromStdString(name),
              QString::fromStdString(out)});
  if (!node.waitForFinished(60000) || node.exitCode() != 0) {
    error = "extracting " + name + " failed: " + node.readAll().toStdString();
    return {};
  }
  return out;
}

namespace {

bool accepting(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

int freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
    port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

MockLlm::~MockLlm() {
  if (process_ && process_->state() != QProcess::NotRunning) {
    process_->terminate();
    if (!process_->waitForFinished(3000)) process_->kill(), process_->waitForFinished(3000);
  }
}

std::string MockLlm::output() const {
  return process_ ? process_->readAll().toStdString() : std::string();
}

bool MockLlm::start(const std::string& configPath, std::string& error) {
  const std::string main = peersDir() + "/node_modules/@dwmkerr/mock-llm/dist/main.js";
  for (int attempt = 0; attempt < 3; ++attempt) {
    port_ = freeLoopbackPort();
    process_ = std::make_unique<QProcess>();
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("PORT", QString::number(port_));
    env.insert("HOST", "127.0.0.1");
    process_->setProcessEnvironment(env);
    process_->setProcessChannelMode(QProcess::MergedChannels);
    process_->start(QString::fromStdString(nodeExecutable()),
                    {QString::fromStdString(main), "--config", QString::fromStdString(configPath)});
    if (!process_->waitForStarted(10000)) continue;
    for (int i = 0; i < 200 && process_->state() == QProcess::Running; ++i) {
      if (accepting(port_)) return true;
      QThread::msleep(50);
    }
    error = "mock-llm did not start: " + process_->readAll().toStdString();
  }
  return false;
}

}  // namespace gw::test
