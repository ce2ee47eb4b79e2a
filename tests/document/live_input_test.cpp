// document/live_input: the workbench's live input on a real rosbridge peer (the test server of
// tests/rosbridge/support) publishing the organized mug cloud: a frame is handed over when
// nothing holds the stream; while something holds it, newer frames replace the pending one
// (dropped and counted, never queued) and each is handed on as frameHeld (what the watch of a
// running plan perceives), and resume() hands over only the newest; a URL that is not
// a WebSocket opens nothing and says why.
#include "document/live_input.h"
#include "sensors/cloud_blob.h"
#include "support/rosbridge_test_server.h"
#include "support/test_main.h"
#include "transport/ros_messages.h"

#include <QSignalSpy>
#include <QtTest/QtTest>

namespace live_input_test {

using namespace gw;

namespace {
const std::string kCloud = "/camera/depth/points";

rosbridge::RosLiveSourceSettings cloudOnly() {
  rosbridge::RosLiveSourceSettings topics;
  topics.colourTopic = topics.depthTopic = topics.cameraInfoTopic = "";
  topics.cloudTopic = kCloud;
  return topics;
}
}  // namespace

class LiveInputTest : public QObject {
  Q_OBJECT

 private slots:
  void a_url_that_is_not_a_websocket_opens_nothing() {
    document::LiveInput live([] { return false; });
    const auto st = live.open(QStringLiteral("http://localhost:9090"), cloudOnly(), document::LiveProtocol::Rosbridge);
    QVERIFY(!st);
    QVERIFY2(QString::fromStdString(st.error()).contains(QStringLiteral("ws://HOST:PORT")), st.error().c_str());
    QVERIFY(!live.isOpen());
  }

  void frames_are_handed_over_unless_held_and_only_the_newest_after_a_hold() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    auto blob = sensors::readPcdBlob(std::string(GW_DATA_DIR) + "/pcd/table_scene_mug_stereo_textured.pcd", 1ull << 30);
    QVERIFY2(blob.ok(), blob.error().c_str());

    bool holding = false;
    document::LiveInput live([&] { return holding; });
    QSignalSpy statuses(&live, &document::LiveInput::status);
    std::vector<double> stamps;
    QString lastDescription;
    std::vector<double> heldStamps;  // what a watch of the cell sees while the stream is held
    connect(&live, &document::LiveInput::frameHeld, this, [&](const Frame& f) { heldStamps.push_back(f.timestampS); });
    connect(&live, &document::LiveInput::frameTaken, this, [&](const Frame& f, const QString& description) {
      stamps.push_back(f.timestampS);
      lastDescription = description;
    });
    const auto st = live.open(server.url().toString(), cloudOnly(), document::LiveProtocol::Rosbridge);
    QVERIFY2(st.ok(), st.ok() ? "" : st.error().c_str());
    QVERIFY(live.isOpen());
    QVERIFY(statuses.count() >= 1);
    QVERIFY(statuses.first().at(1).toString().contains(QStringLiteral("waiting for the first frame")));
    QVERIFY(QTest::qWaitFor([&] { return server.isSubscribed(kCloud); }, 5000));

    server.publish(kCloud, transport::encodePointCloud2(*blob, 1.0, "camera"));
    QVERIFY(QTest::qWaitFor([&] { return stamps.size() == 1; }, 10000));
    QCOMPARE(stamps.front(), 1.0);
    QVERIFY2(lastDescription.contains(QStringLiteral("frame 1 (0 dropped)")), qPrintable(lastDescription));
    QCOMPARE(live.framesTaken(), 1);

    // The document perceives frame 1 and then holds (a step approved): 4 frames arrive.
    holding = true;
    live.resume();  // still held: nothing is handed over
    for (int i = 0; i < 4; ++i) server.publish(kCloud, transport::encodePointCloud2(*blob, 2.0 + i, "camera"));
    QVERIFY(QTest::qWaitFor([&] { return live.source()->framesReceived() == 5; }, 10000));
    QTest::qWait(100);
    QCOMPARE(stamps.size(), std::size_t(1));
    QCOMPARE(live.source()->framesDropped(), std::uint64_t(3));  // the newest one waits
    QCOMPARE(heldStamps, (std::vector<double>{2.0, 3.0, 4.0, 5.0}));  // each one held was handed on to look at

    holding = false;
    live.resume();
    QVERIFY(QTest::qWaitFor([&] { return stamps.size() == 2; }, 5000));
    QCOMPARE(stamps.back(), 5.0);
    QCOMPARE(heldStamps.size(), std::size_t(4));  // a frame taken is not also a held one
    QVERIFY2(lastDescription.contains(QStringLiteral("frame 2 (3 dropped)")), qPrintable(lastDescription));

    live.close();
    QVERIFY(!live.isOpen());
  }
};

GW_TEST_GUILESS_MAIN(LiveInputTest)

}  // namespace live_input_test

#include "live_input_test.moc"
