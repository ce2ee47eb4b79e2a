// The Foxglove tests' peer: tests/foxglove/serve_foxglove.js (the reference FoxgloveServer from
// @foxglove/ws-protocol, npm peers from scripts/install-test-peers.sh) as a child process driven
// by its stdin commands, and the shared frames' pixels it publishes.
#pragma once

#include <QProcess>
#include <QStringList>
#include <QUrl>

#include <string>

namespace gw::test {

constexpr int kWaitMs = 30000;  // a generous bound for a peer on a loaded machine, never a measure

// The Redwood frames' pixels as serve_foxglove.js reads them (RGB bytes, little-endian uint16),
// in the running test's scratch folder; returns the folder.
std::string writeRawFrames();

class FoxglovePeer {
 public:
  ~FoxglovePeer();
  // "" once the server listens, else what went wrong.
  std::string start(const std::string& rawFolder, const QStringList& flags = {});
  QUrl url() const { return QUrl(QStringLiteral("ws://127.0.0.1:%1").arg(port_)); }
  // Sends one command (see serve_foxglove.js) and waits for its "done" line.
  bool command(const QString& line);

 private:
  QString readLine(const QString& prefix);

  QProcess process_;
  int port_ = 0;
};

}  // namespace gw::test
