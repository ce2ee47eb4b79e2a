// The workbench on a live rosbridge stream: the organized mug cloud published as a PointCloud2
// is perceived as it arrives (the mug is found); while a step is approved the stream holds the
// scene under the plan and drops (counts) newer frames instead of queueing them; once nothing is
// approved any more the newest frame is perceived.
#include <QSignalSpy>
#include <QtTest>

#include "transport/ros_messages.h"
#include "sensors/cloud_blob.h"
#include "session/workbench.h"
#include "support/rosbridge_test_server.h"
#include "support/scratch.h"
#include "support/test_main.h"

namespace live_workbench_gui_test {

using namespace gw;

namespace {

const std::string kCloud = "/camera/depth/points";

ui::WorkbenchSettings quietSettings() {
  ui::WorkbenchSettings s = ui::defaultSettings();
  s.archivePath.clear();
  s.outboxFolder = std::string(gw::test::scratchDir()) + "/outbox";
  return s;
}

}  // namespace

class LiveWorkbenchTest : public QObject {
  Q_OBJECT

 private slots:
  void live_frames_are_perceived_and_held_while_a_plan_is_approved() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    auto blob = sensors::readPcdBlob(std::string(GW_DATA_DIR) + "/pcd/table_scene_mug_stereo_textured.pcd",
                            1ull << 30);
    QVERIFY2(blob.ok(), blob.error().c_str());

    ui::Workbench wb(quietSettings());
    rosbridge::RosLiveSourceSettings topics;
    topics.colourTopic = topics.depthTopic = topics.cameraInfoTopic = "";
    topics.cloudTopic = kCloud;
    QVERIFY(wb.input().openLive(server.url().toString(), topics));
    QVERIFY(QTest::qWaitFor([&] { return server.isSubscribed(kCloud); }, 5000));
    QVERIFY(!wb.input().openLive(QStringLiteral("http://not-a-websocket"), topics));

    QSignalSpy scenes(&wb.scene(), &ui::SceneFacet::sceneChanged);
    QCOMPARE(server.publish(kCloud, transport::encodePointCloud2(*blob, 1.0, "camera")), 1);
    QVERIFY(QTest::qWaitFor([&] { return wb.scene().current() != nullptr && !wb.input().perceiving(); }, 60000));
    QCOMPARE(scenes.count(), 1);
    QCOMPARE(wb.scene().current()->markers().size(), std::size_t(1));
    QVERIFY2(wb.statuses().status(document::Component::Sensor).reason.contains(QStringLiteral("live")),
             qPrintable(wb.statuses().status(document::Component::Sensor).reason));

    // The operator approves a step: the scene under it must not change.
    QVERIFY(wb.editing().insertStep(0, QStringLiteral("move_to([0.5, 0.3, 0.2])")));
    QVERIFY(wb.editing().approve(0));
    const auto held = wb.scene().current();
    for (int i = 0; i < 5; ++i) server.publish(kCloud, transport::encodePointCloud2(*blob, 2.0 + i, "camera"));
    // All five have arrived (decoding them takes a while on a loaded machine), then a moment more.
    QVERIFY(QTest::qWaitFor([&] { return wb.input().liveSource()->framesReceived() >= 6; }, 60000));
    QTest::qWait(300);
    QCOMPARE(wb.scene().current(), held);
    QVERIFY(!wb.input().perceiving());
    QVERIFY2(wb.input().liveSource()->framesDropped() >= 3,
             qPrintable(QString::number(wb.input().liveSource()->framesDropped())));
    qInfo("held one scene while 5 frames arrived: %llu dropped, 1 kept pending",
          static_cast<unsigned long long>(wb.input().liveSource()->framesDropped()));

    // Nothing approved any more: the newest frame (stamp 6) is perceived, and only that one.
    QVERIFY(wb.editing().reject(0));
    QVERIFY(QTest::qWaitFor([&] { return wb.scene().current() != held && !wb.input().perceiving(); }, 60000));
    QCOMPARE(wb.scene().current()->frame().timestampS, 6.0);
    QTest::qWait(300);
    QVERIFY(!wb.input().perceiving());
  }
};

GW_TEST_MAIN(LiveWorkbenchTest)

}  // namespace live_workbench_gui_test

#include "live_workbench_gui_test.moc"
