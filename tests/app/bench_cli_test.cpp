// `groundwork bench live` and `bench view` as a user runs them: each prints one JSON line with its
// figures and writes it to --out. live: a short stream from the in-process rosbridge peer is
// received and perceived, the mug marked in each perceived scene; view: pictures of a large cloud,
// then of the moving arm, and the image view's repaints are timed (it needs an X display: a
// missing one fails under CI, else skips).
#include "support/groundwork_process.h"
#include "support/test_main.h"
#include "support/under_ci.h"

#include <QtTest>
#include <nlohmann/json.hpp>

#include <fstream>

namespace bench_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::Run;
QString data(const char* relative) { return gw::test::dataPath(relative); }
QString tmp(const QString& name) { return gw::test::tmpPath(name); }

nlohmann::json lineWrittenTo(const QString& file) {
  std::ifstream in(file.toStdString());
  return in.good() ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
}

}  // namespace

class BenchCliTest : public QObject {
  Q_OBJECT

 private slots:
  void live_streams_frames_into_the_workbench_and_reports_rate_and_latency() {
    const QString file = tmp("bench_live.json");
    const Run r = groundwork({"bench", "live", "--pcd", data("pcd/table_scene_mug_stereo_textured.pcd"), "--rate",
                              "5", "--seconds", "2", "--out", file},
                             240000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto line = nlohmann::json::parse(r.out.trimmed().toStdString());
    for (const char* key : {"published", "received", "dropped", "perceived", "perceived_hz", "latency_ms",
                            "latency_p95_ms", "markers_per_scene"})
      QVERIFY2(line.contains(key), key);
    QCOMPARE(line["published"].get<int>(), 10);
    QCOMPARE(line["received"].get<int>(), 10);  // every colour + depth pair made a frame
    QVERIFY(line["perceived"].get<int>() >= 1);
    QCOMPARE(line["perceived"].get<int>() + line["dropped"].get<int>(), 10);
    QVERIFY(line["latency_ms"].get<double>() > 0);
    QVERIFY(line["latency_p95_ms"].get<double>() >= line["latency_ms"].get<double>());
    QCOMPARE(line["markers_per_scene"].get<double>(), 1.0);  // the mug, in every perceived scene
    // Perceived frames are some of those published 0.2 s apart: between the first and the last
    // perceived one they come at no more than the 5 Hz they were sent at (a little over: jitter).
    if (line["perceived"].get<int>() >= 2)
      QVERIFY2(line["perceived_hz"].get<double>() > 0 && line["perceived_hz"].get<double>() <= 5 * 1.25, r.out.toUtf8().constData());
    QCOMPARE(lineWrittenTo(file), line);
  }

  void view_renders_a_large_cloud_and_reports_its_frame_rate() {
    if (qEnvironmentVariableIsEmpty("DISPLAY"))
      GW_SKIP_OR_FAIL_UNDER_CI("no X display: the 3D view's renderer needs one (run under xvfb-run)");
    const QString file = tmp("bench_view.json");
    const Run r = groundwork({"bench", "view", "--pcd", data("pcd/table_scene_mug_stereo_textured.pcd"), "--points",
                              "400000", "--frames", "3", "--size", "320x240", "--out", file});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto line = nlohmann::json::parse(r.out.trimmed().toStdString());
    QCOMPARE(line["points"].get<int>(), 400000);  // more than the frame has: copies were added
    QVERIFY(line["frame_points"].get<int>() < 400000);
    QVERIFY(line["render_ms"].get<double>() > 0);
    QVERIFY(line["fps"].get<double>() > 0);
    QVERIFY2(!line["renderer"].get<std::string>().empty(), r.out.toUtf8().constData());
    // The moving arm and the image view's repaint, as the workbench draws them while a run plays.
    QVERIFY(line["arm_update_ms"].get<double>() > 0);
    QVERIFY(line["arm_frame_ms"].get<double>() > line["arm_update_ms"].get<double>());
    QVERIFY(line["image_view_ms"].get<double>() > 0);
    QCOMPARE(lineWrittenTo(file), line);
  }

  void bad_options_are_refused_with_a_message_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("message");
    QTest::newRow("live rate 0") << QStringList{"bench", "live", "--rate", "0"} << "--rate";
    QTest::newRow("live seconds text") << QStringList{"bench", "live", "--seconds", "ten"} << "--seconds";
    QTest::newRow("view points 0") << QStringList{"bench", "view", "--points", "0"} << "--points";
    QTest::newRow("view size") << QStringList{"bench", "view", "--size", "640"} << "--size";
  }
  void bad_options_are_refused_with_a_message() {
    QFETCH(QStringList, args);
    QFETCH(QString, message);
    const Run r = groundwork(args);
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
  }
};

GW_TEST_GUILESS_MAIN(BenchCliTest)

}  // namespace bench_cli_test

#include "bench_cli_test.moc"
