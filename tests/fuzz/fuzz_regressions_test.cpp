// Every input a fuzz target ever crashed on (fuzz/regressions/<target>/*), and the seeds of the
// recording and JSON targets, go through the same
// harness again in the normal build: the parser must now return, with its result or an error,
// and the harness's own checks (round trips, chunking independence) must hold. The harnesses are
// compiled in here with their libFuzzer entry points renamed, so they also stay buildable with g++.

// First: the rosbridge and Foxglove harnesses, whose FuzzAccess the client classes befriend (see
// the files).
#define LLVMFuzzerTestOneInput fuzzRosStatus
#include "../../fuzz/fuzz_ros_status.cpp"
#undef LLVMFuzzerTestOneInput
// The Foxglove harness, whose FuzzAccess the Foxglove client befriends.
#define LLVMFuzzerTestOneInput fuzzFoxglove
#include "../../fuzz/fuzz_foxglove.cpp"
#undef LLVMFuzzerTestOneInput

#define GW_FUZZ_SEEDS GW_SOURCE_DIR "/fuzz/seeds"
#define GW_FUZZ_PROMPTS GW_SOURCE_DIR "/prompts"

#define LLVMFuzzerTestOneInput fuzzAction
#include "../../fuzz/fuzz_action.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzPlanJson
#include "../../fuzz/fuzz_plan_json.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzSettings
#include "../../fuzz/fuzz_settings.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzAnswer
#include "../../fuzz/fuzz_answer.cpp"
#undef LLVMFuzzerTestOneInput
// Qt's `emit` keyword macro would eat the stream parsers' emit() member; Qt code after this
// file's includes does not use it.
#undef emit
#define LLVMFuzzerTestOneInput fuzzSse
#include "../../fuzz/fuzz_sse.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzNdjson
#include "../../fuzz/fuzz_ndjson.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzPcd
#define LLVMFuzzerInitialize initPcd
#include "../../fuzz/fuzz_pcd.cpp"
#undef LLVMFuzzerInitialize
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzPly
#define LLVMFuzzerInitialize initPly
#include "../../fuzz/fuzz_ply.cpp"
#undef LLVMFuzzerInitialize
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzKittiBin
#include "../../fuzz/fuzz_kitti_bin.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzKittiCalib
#include "../../fuzz/fuzz_kitti_calib.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzScene
#define LLVMFuzzerInitialize initScene
#include "../../fuzz/fuzz_scene.cpp"
#undef LLVMFuzzerInitialize
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzRosMessages
#include "../../fuzz/fuzz_ros_messages.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzBag
#include "../../fuzz/fuzz_bag.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzMcap
#include "../../fuzz/fuzz_mcap.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzMessageCodecs
#include "../../fuzz/fuzz_message_codecs.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzJsonBounded
#include "../../fuzz/fuzz_json_bounded.cpp"
#undef LLVMFuzzerTestOneInput
// The targets of the second round (issue 23): files, replies, approvals, archives, recordings.
#define LLVMFuzzerTestOneInput fuzzIntrinsics
#include "../../fuzz/fuzz_intrinsics.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzTrajectory
#include "../../fuzz/fuzz_trajectory.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzImageDecode
#include "../../fuzz/fuzz_image_decode.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzCocoMasks
#include "../../fuzz/fuzz_coco_masks.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzMaskImages
#include "../../fuzz/fuzz_mask_images.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzKittiLabels
#include "../../fuzz/fuzz_kitti_labels.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzSceneFile
#define LLVMFuzzerInitialize initSceneFile
#include "../../fuzz/fuzz_scene_file.cpp"
#undef LLVMFuzzerInitialize
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzTaskGoal
#include "../../fuzz/fuzz_task_goal.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzCompletion
#include "../../fuzz/fuzz_completion.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzOllama
#include "../../fuzz/fuzz_ollama.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzHttpHeaders
#include "../../fuzz/fuzz_http_headers.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzSession
#include "../../fuzz/fuzz_session.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzApproval
#include "../../fuzz/fuzz_approval.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzOperatorKeys
#include "../../fuzz/fuzz_operator_keys.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzUrdf
#include "../../fuzz/fuzz_urdf.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzSimFaults
#include "../../fuzz/fuzz_sim_faults.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzArchive
#include "../../fuzz/fuzz_archive.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzFeedbackCache
#include "../../fuzz/fuzz_feedback_cache.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzEvalFiles
#include "../../fuzz/fuzz_eval_files.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzPromptTemplate
#include "../../fuzz/fuzz_prompt_template.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzRecordingTopics
#include "../../fuzz/fuzz_recording_topics.cpp"
#undef LLVMFuzzerTestOneInput

#include <QtTest>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

namespace {

using Entry = int (*)(const std::uint8_t*, std::size_t);

const std::map<std::string, Entry>& targets() {
  static const std::map<std::string, Entry> all = {
      {"action", fuzzAction},       {"plan_json", fuzzPlanJson},       {"settings", fuzzSettings},
      {"answer", fuzzAnswer},       {"sse", fuzzSse},                  {"ndjson", fuzzNdjson},
      {"pcd", fuzzPcd},             {"ply", fuzzPly},                  {"kitti_bin", fuzzKittiBin},
      {"kitti_calib", fuzzKittiCalib}, {"scene", fuzzScene},          {"ros_messages", fuzzRosMessages},
      {"ros_status", fuzzRosStatus}, {"foxglove", fuzzFoxglove},     {"bag", fuzzBag},
      {"mcap", fuzzMcap},           {"message_codecs", fuzzMessageCodecs}, {"json_bounded", fuzzJsonBounded},
      {"intrinsics", fuzzIntrinsics},
      {"trajectory", fuzzTrajectory},
      {"image_decode", fuzzImageDecode},
      {"coco_masks", fuzzCocoMasks},
      {"mask_images", fuzzMaskImages},
      {"kitti_labels", fuzzKittiLabels},
      {"scene_file", fuzzSceneFile},
      {"task_goal", fuzzTaskGoal},
      {"completion", fuzzCompletion},
      {"ollama", fuzzOllama},
      {"http_headers", fuzzHttpHeaders},
      {"session", fuzzSession},
      {"approval", fuzzApproval},
      {"operator_keys", fuzzOperatorKeys},
      {"urdf", fuzzUrdf},
      {"sim_faults", fuzzSimFaults},
      {"archive", fuzzArchive},
      {"feedback_cache", fuzzFeedbackCache},
      {"eval_files", fuzzEvalFiles},
      {"prompt_template", fuzzPromptTemplate},
      {"recording_topics", fuzzRecordingTopics}};
  return all;
}

std::string readAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

class FuzzRegressionsTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    initPcd(nullptr, nullptr);
    initPly(nullptr, nullptr);
    initScene(nullptr, nullptr);
    initSceneFile(nullptr, nullptr);
  }

  void every_input_that_crashed_a_parser_is_now_handled_data() {
    QTest::addColumn<QString>("target");
    QTest::addColumn<QString>("file");
    const std::filesystem::path root = std::filesystem::path(GW_SOURCE_DIR) / "fuzz" / "regressions";
    for (const auto& [name, entry] : targets()) {
      QTest::newRow((name + "/(empty input)").c_str()) << QString::fromStdString(name) << QString();
      const auto dir = root / name;
      if (!std::filesystem::is_directory(dir)) continue;
      for (const auto& file : std::filesystem::directory_iterator(dir))
        QTest::newRow((name + "/" + file.path().filename().string()).c_str())
            << QString::fromStdString(name) << QString::fromStdString(file.path().string());
    }
  }

  // The committed seeds of the newest targets go through their harnesses too: the seeds must be
  // inputs the parsers take, and the harnesses' own checks must hold on them.
  void the_seeds_of_the_recording_and_json_targets_pass_their_harnesses() {
    const std::filesystem::path root = std::filesystem::path(GW_SOURCE_DIR) / "fuzz" / "seeds";
    int seeds = 0;
    for (const char* name : {"bag", "mcap", "message_codecs", "json_bounded"}) {
      QVERIFY2(std::filesystem::is_directory(root / name), name);
      for (const auto& file : std::filesystem::directory_iterator(root / name)) {
        const std::string bytes = readAll(file.path());
        QCOMPARE(targets().at(name)(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
        ++seeds;
      }
    }
    QVERIFY(seeds >= 10);
  }

  // The committed seeds of the second round's targets (real files: camera infos, images, masks,
  // model replies, a recorded session, approvals, keys, trial records, recordings described
  // byte by byte) pass their harnesses too.
  void the_seeds_of_the_file_and_reply_targets_pass_their_harnesses() {
    const std::filesystem::path root = std::filesystem::path(GW_SOURCE_DIR) / "fuzz" / "seeds";
    int seeds = 0;
    for (const char* name : {"image_decode", "mask_images", "completion", "ollama", "http_headers", "sim_faults",
                             "task_goal", "session", "approval", "operator_keys", "eval_files", "archive",
                             "feedback_cache", "recording_topics"}) {
      QVERIFY2(std::filesystem::is_directory(root / name), name);
      for (const auto& file : std::filesystem::directory_iterator(root / name)) {
        const std::string bytes = readAll(file.path());
        QVERIFY2(targets().at(name)(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()) == 0,
                 file.path().string().c_str());
        ++seeds;
      }
    }
    QVERIFY(seeds >= 50);
  }

  void every_input_that_crashed_a_parser_is_now_handled() {
    QFETCH(QString, target);
    QFETCH(QString, file);
    const std::string bytes = file.isEmpty() ? std::string() : readAll(file.toStdString());
    // A parser that still fails its harness's checks aborts here, naming the row.
    QCOMPARE(targets().at(target.toStdString())(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                               bytes.size()),
             0);
  }
};

QTEST_GUILESS_MAIN(FuzzRegressionsTest)
#include "fuzz_regressions_test.moc"
