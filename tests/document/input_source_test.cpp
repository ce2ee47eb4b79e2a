// The workbench's frames (perceiveFrame) reuse the confidence map buffers of an earlier frame once
// no scene holds them, never overwrite a map a scene still shows, and perceive every frame as a
// fresh map would.
#include "document/input_source.h"
#include "document/scene_state.h"
#include "sensors/frame_format.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace input_source_test {

using namespace gw;

namespace {

std::string mugPcd() { return GW_DATA_DIR "/pcd/table_scene_mug_stereo_textured.pcd"; }

std::shared_ptr<document::SceneState> perceive(const document::OpenedInput& input) {
  auto state = document::perceiveFrame(input, 0, perception::PerceptionOptions{});
  if (!state) qFatal("perceiveFrame: %s", state.error().c_str());
  return *state;
}

const double* confidenceData(const document::SceneState& s) {
  return s.perception().confidence.confidence.ptr<double>(0);
}

}  // namespace

class InputSourceTest : public QObject {
  Q_OBJECT

 private slots:
  // The command line names the KITTI frame's three files one by one (--image, --lidar,
  // --kitti-calib): the registry's kitti format opens them as the folder form does.
  void a_kitti_frame_opens_from_its_three_files_as_from_its_folder() {
    const std::string dir = GW_DATA_DIR "/kitti/000008";
    const sensors::FrameFormat* kitti = document::inputFormats().named("kitti");
    QVERIFY(kitti);
    auto files = kitti->open({dir + "/image_2.png", dir + "/velodyne.bin", dir + "/calib.txt"}, {});
    QVERIFY2(files.ok(), files.error().c_str());
    auto folder = kitti->open({dir}, {});
    QVERIFY2(folder.ok(), folder.error().c_str());
    auto a = files->source->frame(0);
    QVERIFY2(a.ok(), a.error().c_str());
    auto b = folder->source->frame(0);
    QVERIFY2(b.ok(), b.error().c_str());
    QVERIFY(a->fromLidar() && b->fromLidar());
    QCOMPARE(a->lidarCamera.size(), b->lidarCamera.size());
    QVERIFY(a->lidarCamera.size() > 1000);
    QVERIFY(folder->masksPath.size() > 0);  // the folder's label_2.txt
    QVERIFY(files->masksPath.empty());      // three files name no labels

    // A bad calibration is an error naming it; a path that is no KITTI folder is refused, not read.
    auto badCalib = kitti->open({dir + "/image_2.png", dir + "/velodyne.bin", mugPcd()}, {});
    QVERIFY(!badCalib.ok());
    QVERIFY2(badCalib.error().find(mugPcd()) != std::string::npos, badCalib.error().c_str());
    auto notFolder = kitti->open({GW_DATA_DIR "/tum"}, {});
    QVERIFY(!notFolder.ok());
    QVERIFY2(notFolder.error().find("not a KITTI frame folder") != std::string::npos, notFolder.error().c_str());
  }

  void a_shown_map_is_kept_and_a_released_one_is_reused() {
    auto input = document::openInput({mugPcd()});
    QVERIFY2(input.ok(), input.error().c_str());
    // The same frame perceived on its own, for comparison.
    segmentation::TabletopSegmenter segmenter;
    auto frame = input->source->frame(0);
    QVERIFY2(frame.ok(), frame.error().c_str());
    auto fresh = perception::runPerception(*frame, {}, segmenter, perception::PerceptionOptions{});
    QVERIFY2(fresh.ok(), fresh.error().c_str());

    auto first = perceive(*input);
    const cv::Mat shown = first->perception().confidence.confidence.clone();
    auto second = perceive(*input);  // `first` is still shown: its map must stay as it was
    QVERIFY(confidenceData(*second) != confidenceData(*first));
    QCOMPARE(confidence::maxAbsDifference(first->perception().confidence.confidence, shown), 0.0);

    // Once `first` is released, a later frame perceives into its buffers, with the same result.
    const double* released = confidenceData(*first);
    first.reset();
    auto third = perceive(*input);
    QCOMPARE(confidenceData(*third), released);
    QVERIFY(confidenceData(*third) != confidenceData(*second));
    for (const auto* s : {second.get(), third.get()}) {
      const confidence::ConfidenceMap& m = s->perception().confidence;
      QCOMPARE(confidence::maxAbsDifference(m.confidence, fresh->confidence.confidence), 0.0);
      for (size_t n = 0; n < 4; ++n) QCOMPARE(confidence::maxAbsDifference(m.entropy[n], fresh->confidence.entropy[n]), 0.0);
      QCOMPARE(s->markers().size(), fresh->markers.size());
    }
  }
};

int testMain(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  InputSourceTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace input_source_test

#include "input_source_test.moc"
