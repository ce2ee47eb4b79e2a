// Runs serve_foxglove.js and writes the frames it publishes (see the header).
#include "foxglove_peer.h"

#include "support/peers.h"
#include "support/recording_writers.h"

#include <QElapsedTimer>
#include <QProcessEnvironment>
#include <QtTest/QtTest>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace gw::test {

std::string writeRawFrames() {
  const std::string raw = scratch("raw");
  std::filesystem::create_directories(raw);
  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%05d", i);
    const std::string base = std::string(GW_DATA_DIR) + "/redwood_livingroom/";
    cv::Mat rgb;
    cv::cvtColor(cv::imread(base + "color/" + name + ".jpg", cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
    const cv::Mat depth = cv::imread(base + "depth/" + name + ".png", cv::IMREAD_UNCHANGED);
    std::ofstream(raw + "/color_" + name + ".rgb", std::ios::binary)
        .write(reinterpret_cast<const char*>(rgb.data), std::streamsize(rgb.total() * rgb.elemSize()));
    std::ofstream(raw + "/depth_" + name + ".u16", std::ios::binary)
        .write(reinterpret_cast<const char*>(depth.data), std::streamsize(depth.total() * depth.elemSize()));
  }
  return raw;
}

FoxglovePeer::~FoxglovePeer() {
  if (process_.state() == QProcess::NotRunning) return;
  process_.closeWriteChannel();  // the script closes its sockets and exits at the end of stdin
  if (!process_.waitForFinished(5000)) {
    process_.kill();
    process_.waitForFinished(5000);
  }
}

std::string FoxglovePeer::start(const std::string& rawFolder, const QStringList& flags) {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("NODE_PATH", QString::fromStdString(peersDir() + "/node_modules"));
  process_.setProcessEnvironment(env);
  process_.setReadChannel(QProcess::StandardOutput);
  process_.start(QString::fromStdString(nodeExecutable()),
                 QStringList{QStringLiteral(GW_SOURCE_DIR "/tests/foxglove/serve_foxglove.js"),
                             QStringLiteral(GW_DATA_DIR), QString::fromStdString(rawFolder)} + flags);
  const QString line = readLine(QStringLiteral("listening "));
  if (line.isEmpty())
    return "serve_foxglove.js did not start: " + process_.readAllStandardError().toStdString();
  port_ = line.mid(10).toInt();
  return {};
}

bool FoxglovePeer::command(const QString& line) {
  process_.write((line + '\n').toUtf8());
  return !readLine("done " + line).isEmpty();
}

QString FoxglovePeer::readLine(const QString& prefix) {
  QElapsedTimer waited;
  waited.start();
  while (waited.elapsed() < kWaitMs) {
    while (process_.canReadLine()) {
      const QString line = QString::fromUtf8(process_.readLine()).trimmed();
      if (line.startsWith(prefix)) return line;
    }
    if (process_.state() == QProcess::NotRunning) return {};
    QTest::qWait(20);  // serves the client's socket (and the peer's pipes) meanwhile
  }
  return {};
}

}  // namespace gw::test
