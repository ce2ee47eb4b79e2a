// The live Foxglove source against the reference server (@foxglove/ws-protocol's FoxgloveServer,
// tests/foxglove/serve_foxglove.js) publishing the shared Redwood frames as real sensor_msgs in
// cdr, ros1 and json: the channels are listed as advertised, the frames equal the shared files'
// (colour exact, depth within its format's quantisation), a busy consumer keeps only the newest
// frame, and an unreachable server, a server without the subprotocol, a channel of an unknown
// encoding or schema and truncated messages are errors naming the URL and the channel.
#include "foxglove/foxglove_client.h"
#include "foxglove/foxglove_source.h"
#include "support/foxglove_peer.h"
#include "support/peers.h"
#include "support/recording_writers.h"
#include "support/test_main.h"

#include <QSignalSpy>
#include <QtTest/QtTest>

#include <memory>

namespace foxglove_live_test {

using namespace gw;
using foxglove::FoxgloveClient;
using foxglove::FoxgloveLiveSource;
using test::FoxglovePeer;
using test::kWaitMs;

namespace {

// A client and a source on the peer.
struct Rig {
  FoxgloveClient client;
  std::unique_ptr<FoxgloveLiveSource> source;

  void open(const QUrl& url, transport::LiveTopics topics) {
    source = std::make_unique<FoxgloveLiveSource>(client, std::move(topics));
    client.connectTo(url);
  }
  // The source asked for n channels and the server has them subscribed.
  bool subscribed(FoxglovePeer& peer, std::size_t n) {
    return QTest::qWaitFor([&] { return source->subscribedTopics().size() == n; }, kWaitMs) &&
           peer.command(QStringLiteral("subscribed %1").arg(n));
  }
};

transport::LiveTopics rgbdTopics(const QString& colour, const QString& depth, const QString& info) {
  transport::LiveTopics t;
  t.colourTopic = colour.toStdString();
  t.depthTopic = depth.toStdString();
  t.cameraInfoTopic = info.toStdString();
  return t;
}

}  // namespace

class FoxgloveLiveTest : public QObject {
  Q_OBJECT
  std::string raw_;

 private slots:
  void initTestCase() {
    GW_REQUIRE_PEER(test::missingPeer("@foxglove/ws-protocol"));
    GW_REQUIRE_PEER(test::missingPeer("@foxglove/rosmsg-serialization"));
    raw_ = test::writeRawFrames();
  }

  void the_advertised_channels_are_listed() {
    FoxglovePeer peer;
    const std::string error = peer.start(raw_);
    QVERIFY2(error.empty(), error.c_str());
    FoxgloveClient client;
    client.connectTo(peer.url());
    QVERIFY(QTest::qWaitFor([&] { return client.channels().size() == 14; }, kWaitMs));
    QVERIFY(client.serverInfo().name.find("ws-protocol") != std::string::npos);
    const foxglove::Channel* c = client.channelOfTopic("/camera/depth/image_rect_raw");
    QVERIFY(c != nullptr);
    QCOMPARE(QString::fromStdString(c->encoding), QStringLiteral("cdr"));
    QCOMPARE(QString::fromStdString(c->schemaName), QStringLiteral("sensor_msgs/msg/Image"));
    QCOMPARE(QString::fromStdString(client.channelOfTopic("/ros1/color/camera_info")->schemaName),
             QStringLiteral("sensor_msgs/CameraInfo"));
    QCOMPARE(QString::fromStdString(client.channelOfTopic("/json/color/image_raw")->encoding),
             QStringLiteral("json"));
  }

  void every_encoding_gives_the_frames_of_the_shared_files_data() {
    QTest::addColumn<QString>("colour");
    QTest::addColumn<QString>("depth");
    QTest::addColumn<QString>("info");
    QTest::addColumn<double>("depthTolerance");
    // 16UC1 is the recorded millimetres: the same metres as the file. 32FC1 holds them as float.
    QTest::newRow("cdr rgb8 and 16UC1") << "/camera/color/image_raw" << "/camera/depth/image_rect_raw"
                                        << "/camera/color/camera_info" << 0.0;
    QTest::newRow("cdr rgb8 and 32FC1") << "/camera/color/image_raw" << "/camera/depth/image_float"
                                        << "/camera/color/camera_info" << 1e-6;
    QTest::newRow("cdr jpeg and 16UC1") << "/camera/color/image_raw/compressed" << "/camera/depth/image_rect_raw"
                                        << "/camera/color/camera_info" << 0.0;
    QTest::newRow("ros1 rgb8 and 16UC1") << "/ros1/color/image_raw" << "/ros1/depth/image_rect_raw"
                                         << "/ros1/color/camera_info" << 0.0;
    QTest::newRow("json rgb8 and 32FC1") << "/json/color/image_raw" << "/json/depth/image_float"
                                         << "/json/color/camera_info" << 1e-6;
  }
  void every_encoding_gives_the_frames_of_the_shared_files() {
    QFETCH(QString, colour);
    QFETCH(QString, depth);
    QFETCH(QString, info);
    QFETCH(double, depthTolerance);
    FoxglovePeer peer;
    const std::string error = peer.start(raw_);
    QVERIFY2(error.empty(), error.c_str());
    Rig rig;
    rig.open(peer.url(), rgbdTopics(colour, depth, info));
    QSignalSpy frames(rig.source.get(), &transport::LiveFrameSource::frameReady);
    QVERIFY(rig.subscribed(peer, 3));
    for (int i = 0; i < 5; ++i) {
      QVERIFY(peer.command(QStringLiteral("publish %1").arg(i)));
      QVERIFY2(QTest::qWaitFor([&] { return frames.count() == i + 1; }, kWaitMs),
               qPrintable(rig.source->lastError()));
      auto frame = rig.source->frame(0);
      QVERIFY2(frame, frame ? "" : frame.error().c_str());
      const Frame expected = test::redwoodFrame(i);
      QCOMPARE(test::maxColourGap(*frame, expected), 0.0);
      const double gap = test::maxPointGap(*frame, expected);
      QVERIFY2(gap <= depthTolerance, qPrintable(QString::number(gap)));
      QVERIFY(std::abs(frame->timestampS - (10 + i / 30.0)) < 1e-6);
      QVERIFY(std::abs(frame->K.fx - 525) < 1e-9 && std::abs(frame->K.cy - 239.5) < 1e-9);
    }
    QCOMPARE(rig.source->errorCount(), std::uint64_t(0));
    QCOMPARE(rig.source->framesDropped(), std::uint64_t(0));
    QVERIFY(rig.source->describe().find(peer.url().toString().toStdString()) != std::string::npos);
  }

  void an_organized_cloud_channel_gives_the_frame_of_the_shared_files() {
    FoxglovePeer peer;
    const std::string error = peer.start(raw_);
    QVERIFY2(error.empty(), error.c_str());
    Rig rig;
    transport::LiveTopics topics = rgbdTopics("", "", "");
    topics.cloudTopic = "/camera/depth/points";
    rig.open(peer.url(), topics);
    QSignalSpy frames(rig.source.get(), &transport::LiveFrameSource::frameReady);
    QVERIFY(rig.subscribed(peer, 1));
    QVERIFY(peer.command(QStringLiteral("publish 2")));
    QVERIFY2(QTest::qWaitFor([&] { return frames.count() == 1; }, kWaitMs), qPrintable(rig.source->lastError()));
    auto frame = rig.source->frame(0);
    QVERIFY2(frame, frame ? "" : frame.error().c_str());
    const Frame expected = test::redwoodFrame(2);
    QCOMPARE(test::maxColourGap(*frame, expected), 0.0);
    QVERIFY(test::maxPointGap(*frame, expected) < 1e-5);
    QVERIFY(std::abs(frame->timestampS - (10 + 2 / 30.0)) < 1e-5);
  }

  void a_busy_consumer_keeps_only_the_newest_frame() {
    FoxglovePeer peer;
    const std::string error = peer.start(raw_);
    QVERIFY2(error.empty(), error.c_str());
    Rig rig;
    rig.open(peer.url(), rgbdTopics("/camera/color/image_raw", "/camera/depth/image_rect_raw",
                                    "/camera/color/camera_info"));
    QSignalSpy frames(rig.source.get(), &transport::LiveFrameSource::frameReady);
    QVERIFY(rig.subscribed(peer, 3));
    QVERIFY(peer.command(QStringLiteral("publish 0")));
    QVERIFY(QTest::qWaitFor([&] { return frames.count() == 1; }, kWaitMs));

    // The consumer is busy while twelve frames arrive as fast as the server sends them.
    rig.source->setBusy(true);
    QVERIFY(peer.command(QStringLiteral("burst 12")));
    QVERIFY2(QTest::qWaitFor([&] { return rig.source->framesReceived() == 13; }, kWaitMs),
             qPrintable(QString::number(rig.source->framesReceived())));
    QCOMPARE(frames.count(), 1);
    QVERIFY(rig.source->hasPending());
    QCOMPARE(rig.source->framesDropped(), std::uint64_t(11));
    QCOMPARE(rig.source->frame(0)->timestampS, 10.0);  // the frame in hand stays until released

    rig.source->setBusy(false);
    QCOMPARE(frames.count(), 2);
    QVERIFY(!rig.source->hasPending());
    auto newest = rig.source->frame(0);
    QVERIFY(newest);
    QVERIFY(std::abs(newest->timestampS - (20 + 11 / 30.0)) < 1e-6);
    QCOMPARE(test::maxColourGap(*newest, test::redwoodFrame(11 % 5)), 0.0);
    qInfo("12 frames while busy: %llu dropped, the newest kept", (unsigned long long)rig.source->framesDropped());
  }

  void errors_name_the_server_and_the_channel_data() {
    QTest::addColumn<QString>("peerMode");  // "none": no server; else serve_foxglove.js's flags
    QTest::addColumn<QString>("colour");
    QTest::addColumn<QString>("trigger");   // a command once the channels are subscribed
    QTest::addColumn<QString>("expected");  // after the URL
    QTest::newRow("unreachable server") << "none" << "/camera/color/image_raw" << ""
                                        << "cannot connect to %1";
    QTest::newRow("server without the subprotocol") << "--no-subprotocol" << "/camera/color/image_raw" << ""
        << "%1 does not speak the Foxglove WebSocket protocol: asked for the subprotocol foxglove.websocket.v1";
    QTest::newRow("channel of an unknown encoding") << "" << "/camera/color/image_protobuf" << ""
        << "%1: channel /camera/color/image_protobuf (id 13): unknown message encoding 'protobuf'";
    QTest::newRow("channel of an unknown schema") << "" << "/camera/color/foxglove_image" << ""
        << "%1: channel /camera/color/foxglove_image (id 14): its schema 'foxglove_msgs/msg/RawImage' is not one a colour topic carries";
    QTest::newRow("truncated message header") << "" << "/camera/color/image_raw" << "truncated-header"
        << "%1: a binary messageData of 7 bytes is truncated";
    QTest::newRow("truncated message payload") << "" << "/camera/color/image_raw"
        << "truncated-payload /camera/color/image_raw"
        << "%1 channel /camera/color/image_raw: the CDR Image is truncated or corrupt";
  }
  void errors_name_the_server_and_the_channel() {
    QFETCH(QString, peerMode);
    QFETCH(QString, colour);
    QFETCH(QString, trigger);
    QFETCH(QString, expected);
    FoxglovePeer peer;
    QUrl url = QUrl(QStringLiteral("ws://127.0.0.1:%1").arg(test::freeLoopbackPort()));
    if (peerMode != QStringLiteral("none")) {
      const std::string error = peer.start(raw_, peerMode.isEmpty() ? QStringList{} : QStringList{peerMode});
      QVERIFY2(error.empty(), error.c_str());
      url = peer.url();
    }
    Rig rig;
    rig.open(url, rgbdTopics(colour, "/camera/depth/image_rect_raw", "/camera/color/camera_info"));
    QSignalSpy errors(rig.source.get(), &transport::LiveFrameSource::error);
    if (!trigger.isEmpty()) {
      QVERIFY(rig.subscribed(peer, 3));
      QVERIFY(peer.command(trigger));
    }
    QVERIFY(QTest::qWaitFor([&] { return errors.count() > 0; }, kWaitMs));
    const QString message = errors.first().first().toString();
    const QString want = expected.arg(url.toString());
    QVERIFY2(message.contains(want), qPrintable(message + "\n  expected: " + want));
    if (trigger == QStringLiteral("truncated-header"))
      QVERIFY2(message.contains(QStringLiteral("channel /camera/")), qPrintable(message));
    qInfo("%s", qPrintable(message));
  }
};

GW_TEST_GUILESS_MAIN(FoxgloveLiveTest)

}  // namespace foxglove_live_test

#include "foxglove_live_test.moc"
