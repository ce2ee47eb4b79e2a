// The workbench on a live Foxglove WebSocket stream (the reference server of
// tests/foxglove/serve_foxglove.js): the colour, depth and camera info channels are subscribed
// once advertised, the first frame is perceived and is the shared Redwood frame; a server that
// does not speak the protocol puts the sensor in error with a line naming it.
#include "session/workbench.h"
#include "support/foxglove_peer.h"
#include "support/peers.h"
#include "support/recording_writers.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QSignalSpy>
#include <QtTest>

namespace foxglove_workbench_gui_test {

using namespace gw;

namespace {

ui::WorkbenchSettings quietSettings() {
  ui::WorkbenchSettings s = ui::defaultSettings();
  s.archivePath.clear();
  s.outboxFolder = std::string(gw::test::scratchDir()) + "/outbox";
  return s;
}

rosbridge::RosLiveSourceSettings redwoodTopics() {
  rosbridge::RosLiveSourceSettings topics;
  topics.colourTopic = "/camera/color/image_raw";
  topics.depthTopic = "/camera/depth/image_rect_raw";
  topics.cameraInfoTopic = "/camera/color/camera_info";
  return topics;
}

}  // namespace

class FoxgloveWorkbenchTest : public QObject {
  Q_OBJECT
  std::string raw_;

 private slots:
  void initTestCase() {
    GW_REQUIRE_PEER(test::missingPeer("@foxglove/ws-protocol"));
    GW_REQUIRE_PEER(test::missingPeer("@foxglove/rosmsg-serialization"));
    raw_ = test::writeRawFrames();
  }

  void a_foxglove_stream_is_perceived_frame_by_frame() {
    test::FoxglovePeer peer;
    const std::string error = peer.start(raw_);
    QVERIFY2(error.empty(), error.c_str());
    ui::Workbench wb(quietSettings());
    QVERIFY(wb.input().openLive(peer.url().toString(), redwoodTopics(), ui::LiveProtocol::Foxglove));
    QVERIFY(wb.input().live());
    // The source's last line before a frame: the camera info channel is subscribed.
    QVERIFY(QTest::qWaitFor([&] {
      return wb.statuses().status(document::Component::Sensor).reason.contains(QStringLiteral("subscribed to")) &&
             wb.statuses().status(document::Component::Sensor).reason.contains(QStringLiteral("camera_info"));
    }, test::kWaitMs));
    QVERIFY(peer.command(QStringLiteral("subscribed 3")));
    QVERIFY(peer.command(QStringLiteral("publish 3")));
    QVERIFY2(QTest::qWaitFor([&] { return wb.scene().current() != nullptr && !wb.input().perceiving(); }, 60000),
             qPrintable(wb.statuses().status(document::Component::Sensor).reason));
    const Frame& frame = wb.scene().current()->frame();
    const Frame expected = test::redwoodFrame(3);
    QCOMPARE(test::maxColourGap(frame, expected), 0.0);
    QCOMPARE(test::maxPointGap(frame, expected), 0.0);
    QVERIFY(std::abs(frame.timestampS - (10 + 3 / 30.0)) < 1e-6);
    QCOMPARE(wb.input().liveSource()->framesReceived(), std::uint64_t(1));
  }

  void a_server_without_the_protocol_is_an_error_naming_it() {
    test::FoxglovePeer peer;
    const std::string error = peer.start(raw_, {QStringLiteral("--no-subprotocol")});
    QVERIFY2(error.empty(), error.c_str());
    ui::Workbench wb(quietSettings());
    QVERIFY(wb.input().openLive(peer.url().toString(), redwoodTopics(), ui::LiveProtocol::Foxglove));
    QVERIFY(QTest::qWaitFor([&] {
      return wb.statuses().status(document::Component::Sensor).health == document::Health::Error;
    }, test::kWaitMs));
    const QString reason = wb.statuses().status(document::Component::Sensor).reason;
    QVERIFY2(reason.contains(peer.url().toString()) && reason.contains(QStringLiteral("foxglove.websocket.v1")),
             qPrintable(reason));
  }
};

GW_TEST_MAIN(FoxgloveWorkbenchTest)

}  // namespace foxglove_workbench_gui_test

#include "foxglove_workbench_gui_test.moc"
