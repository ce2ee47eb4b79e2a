// Every input a fuzz target ever crashed on (fuzz/regressions/<target>/*), and every committed
// seed of every target (fuzz/seeds/<target>/*), go through the same harness again in the normal
// build: the parser must now return, with its result or an error, and the harness's own checks
// (round trips, chunking independence) must hold. Beyond not crashing, the first fourteen
// targets' parsers are asked directly about a known-good and a known-bad seed each, and must give
// the documented outcome: the value read, or the error naming the problem. The harnesses are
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
#define LLVMFuzzerTestOneInput fuzzReplanPlan
#include "../../fuzz/fuzz_replan_plan.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzWorkbenchSession
#include "../../fuzz/fuzz_workbench_session.cpp"
#include "support/test_main.h"
#undef LLVMFuzzerTestOneInput

#include <QtTest>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

namespace fuzz_regressions_test {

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
      {"recording_topics", fuzzRecordingTopics},
      {"replan_plan", fuzzReplanPlan},
      {"workbench_session", fuzzWorkbenchSession}};
  return all;
}

std::string readAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string writeScratch(const std::string& name, const std::string& bytes) {
  const std::string path = gw::fuzz::scratchPath(name);
  gw::fuzz::writeFile(path, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  return path;
}

template <typename T>
std::string errorOr(const gw::Result<T>& r, const std::string& ok) {
  return r ? "ok: " + ok : "error: " + r.error();
}

// What the parser behind `target` makes of `bytes` (read as its harness reads them): "ok: " and a
// summary of the value, or "error: " and the parser's message.
std::string outcomeOf(const std::string& target, const std::string& bytes) {
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  const auto json = [&] { return nlohmann::json::parse(bytes, nullptr, false); };
  if (target == "action") {
    const auto parse = gw::plan::parseAction(bytes);
    return parse.ok() ? "ok: " + gw::plan::formatAction(*parse.action) : "error: " + parse.error->message;
  }
  if (target == "plan_json") {
    const auto plan = gw::plan::planFromJson(json(), "seed");
    if (!plan) return "error: " + plan.error();
    for (const auto& step : plan->steps)  // each step's action is parsed as it is read
      if (!step.parse.ok()) return "error: step " + step.id + ": " + step.parse.error->message;
    return "ok: " + std::to_string(plan->steps.size()) + " steps";
  }
  if (target == "settings") {
    const auto settings = gw::plan::verifierSettingsFromJson(json());
    return errorOr(settings, settings ? gw::plan::toJson(*settings).dump() : "");
  }
  if (target == "answer") {
    static const std::vector<nlohmann::json> schemas = loadAnswerSchemas();
    const auto check = gw::models::interpretAnswer(bytes.substr(1), schemas[data[0] % schemas.size()], "seed");
    return check.error.empty() ? "ok: " + check.parsed.dump() : "error: " + check.error;
  }
  if (target == "sse") {  // bytes 0 and 1 steer the harness; the stream follows its cut sizes
    const std::size_t cutBytes = std::min<std::size_t>(data[1] % 9, bytes.size() - 2);
    const SseRun run = parseSse(bytes.substr(2 + cutBytes), {}, SIZE_MAX);
    std::string out = run.ok ? "ok: " : "error: stopped, ";
    out += std::to_string(run.events.size()) + " events";
    for (const auto& [event, text] : run.events) out += " | " + text;
    return out;
  }
  if (target == "ndjson") {
    const std::size_t maxLine = data[1] == 0 ? (4u << 20) : data[1];
    const std::size_t cutBytes = std::min<std::size_t>(data[2] % 9, bytes.size() - 3);
    const LineRun run = splitLines(bytes.substr(3 + cutBytes), {}, maxLine, SIZE_MAX);
    if (run.overflowed) return "error: a line over the " + std::to_string(maxLine) + "-byte limit";
    return (run.ok ? "ok: " : "error: stopped, ") + std::to_string(run.lines.size()) + " lines";
  }
  if (target == "pcd") {
    const auto frame = gw::sensors::loadOrganizedPcd(writeScratch("seed.pcd", bytes));
    return errorOr(frame, frame ? std::to_string(frame->width()) + "x" + std::to_string(frame->height()) : "");
  }
  if (target == "ply") {
    const auto scan = gw::sensors::loadLidarScan(writeScratch("seed.ply", bytes));
    return errorOr(scan, scan ? std::to_string(scan->points.size()) + " points" : "");
  }
  if (target == "kitti_bin") {
    const auto scan = gw::sensors::loadKittiBin(writeScratch("seed.bin", bytes));
    return errorOr(scan, scan ? std::to_string(scan->points.size()) + " points" : "");
  }
  if (target == "kitti_calib") {
    const auto calib = gw::sensors::loadKittiCalib(writeScratch("seed_calib.txt", bytes));
    if (!calib) return "error: " + calib.error();
    char summary[96];  // P2's focal length and principal point
    std::snprintf(summary, sizeof summary, "fx %.4f cx %.4f cy %.4f", calib->K.fx, calib->K.cx, calib->K.cy);
    return std::string("ok: ") + summary;
  }
  if (target == "scene") {  // beside the small real files the harness reads (copied again: other harnesses share the folder)
    std::filesystem::copy(std::string(GW_FUZZ_SEEDS) + "/scene_files", gw::fuzz::scratchDir(),
                          std::filesystem::copy_options::overwrite_existing | std::filesystem::copy_options::recursive);
    const auto scene = gw::sensors::loadSceneDescription(writeScratch("seed_scene.json", bytes));
    return errorOr(scene, scene ? "scene '" + scene->name + "'" : "");
  }
  if (target == "ros_messages") {
    const auto image = gw::transport::decodeImage(json(), "/seed");
    return errorOr(image, image ? image->encoding + " " + std::to_string(image->image.cols) + "x" + std::to_string(image->image.rows) : "");
  }
  if (target == "replan_plan") {  // the executed_prefix block, then the settings of a run from step K+1
    const auto file = gw::parseJsonBounded(bytes, "seed");
    if (!file) return "error: " + file.error();
    const auto prefix = gw::loop::executedPrefixFromJson(*file, "seed");
    if (!prefix) return "error: " + prefix.error();
    if (!*prefix) return "ok: no executed_prefix";
    const auto plan = gw::loop::planOfPlanFile(*file, "seed");
    if (!plan) return "error: " + plan.error();
    const auto settings = gw::loop::settingsFromExecutedPrefix(**prefix, *plan, static_cast<long long>((*prefix)->executed) + 1,
                                                               gw::plan::VerifierSettings{}, "seed");
    if (!settings) return "error: " + settings.error();
    return "ok: from step " + std::to_string((*prefix)->executed + 1) + ", held '" + (*prefix)->held + "'";
  }
  return "no outcome check for " + target;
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

  // Every committed seed folder named after a target goes through that target's harness: the
  // seeds must be inputs the parsers take or refuse, and the harnesses' own checks must hold.
  void every_seed_of_every_target_passes_its_harness() {
    const std::filesystem::path root = std::filesystem::path(GW_SOURCE_DIR) / "fuzz" / "seeds";
    int seeds = 0, targetsSeeded = 0;
    for (const auto& [name, entry] : targets()) {
      if (!std::filesystem::is_directory(root / name)) continue;
      int here = 0;
      for (const auto& file : std::filesystem::directory_iterator(root / name)) {
        const std::string bytes = readAll(file.path());
        QVERIFY2(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()) == 0,
                 file.path().string().c_str());
        ++here;
      }
      seeds += here;
      targetsSeeded += here > 0 ? 1 : 0;
    }
    QVERIFY2(targetsSeeded >= 31, std::to_string(targetsSeeded).c_str());
    QVERIFY2(seeds >= 130, std::to_string(seeds).c_str());
  }

  // The documented outcome of a known-good and a known-bad seed of each of the first fourteen
  // targets, from the parser itself (ros_status and foxglove drive a whole client and are checked
  // by their own tests): what the good one reads as, and the reason the bad one is refused.
  void the_first_targets_give_the_documented_outcome_on_their_seeds_data() {
    QTest::addColumn<QString>("target");
    QTest::addColumn<QString>("file");  // under fuzz/
    QTest::addColumn<QString>("outcome");  // a part of outcomeOf's text
    const auto row = [](const char* target, const char* file, const char* outcome) {
      QTest::newRow((std::string(target) + "/" + file).c_str()) << target << file << outcome;
    };
    row("action", "seeds/action/good_move_to.txt", "ok: move_to([0.4, 0.1, 0.2])");
    row("action", "seeds/action/good_grasp_with_force.txt", "ok: grasp('mug', force=4)");
    row("action", "seeds/action/bad_unclosed.txt", "error: ");
    row("action", "seeds/action/bad_unknown_action.txt", "error: unknown function 'teleport'");
    row("plan_json", "seeds/plan_json/good_three_steps.json", "ok: 3 steps");
    row("plan_json", "seeds/plan_json/bad_no_task_steps.json", "error: ");
    row("plan_json", "seeds/plan_json/bad_unknown_action.json", "error: step 1: unknown function 'fly_to'");
    row("settings", "seeds/settings/full.json", "\"max_force\":10.0");
    row("settings", "seeds/settings/bad_negative_force.json", "error: verifier settings: max_force must be a number in [0.00, 1000.00]");
    row("answer", "seeds/answer/good_fenced_direct.txt", "ok: {\"flag\":1,");
    row("answer", "seeds/answer/bad_no_json.txt", "error: unparsable answer: seed answered, but the answer holds no JSON object");
    row("sse", "seeds/sse/openai_stream.bin", "ok: 5 events | {\"id\": \"c1\"");
    row("sse", "seeds/sse/cr_only.bin", "ok: 5 events | {\"id\": \"c1\"");  // CR-only line ends split the same
    row("ndjson", "seeds/ndjson/ollama_stream.bin", "ok: 4 lines");
    row("ndjson", "seeds/ndjson/bad_line_over_the_limit.bin", "error: a line over the 16-byte limit");
    row("pcd", "seeds/pcd/organized_ascii.pcd", "ok: 12x10");
    row("pcd", "regressions/pcd/declares_3gb.pcd", "its header has no DATA line");
    // An ASCII value its field's type cannot hold is refused, not cast (undefined for a float32).
    row("pcd", "regressions/pcd/ascii_float_beyond_float_range.pcd", "'1e300' is not a number, or is out of the range of field 'z'");
    row("pcd", "regressions/pcd/ascii_integer_beyond_uchar.pcd", "'910' is not a number, or is out of the range of field 'intensity'");
    row("ply", "seeds/ply/ascii.ply", "ok: 16 points");
    row("ply", "regressions/ply/vertex_list_property.ply", "PLY header gives the vertices a list property (not supported)");
    // Found by the long run: an ASCII value of 910 for a uchar property was cast to its type (UB).
    row("ply", "regressions/ply/ascii_value_out_of_uchar_range.ply", "property '$blue', does not fit its type uchar");
    row("kitti_bin", "seeds/kitti_bin/good_two_points.bin", "ok: 2 points");
    row("kitti_bin", "seeds/kitti_bin/bad_not_whole_points.bin", "truncated: 20 bytes is not a whole number of points");
    // P2 of KITTI's frame 000008: 7.215377e+02 0 6.095593e+02 ... 7.215377e+02 1.728540e+02
    row("kitti_calib", "seeds/kitti_calib/good_kitti_000008.txt", "ok: fx 721.5377 cx 609.5593 cy 172.8540");
    row("kitti_calib", "seeds/kitti_calib/bad_without_p2.txt", "missing key 'P2'");
    row("kitti_calib", "seeds/kitti_calib/bad_word_in_r0.txt", "key 'R0_rect': 'abc' is not a number");
    row("scene", "seeds/scene/pcd.json", "ok: scene 'pcd'");
    row("scene", "seeds/scene/bad_missing_cloud.json", "missing.pcd: no such file");
    row("ros_messages", "seeds/ros_messages/image_rgb8.json", "ok: rgb8 4x3");
    row("ros_messages", "seeds/ros_messages/bad_image_data_short.json", "data has 4 bytes, but step 6 x height 1 is 6 (truncated)");
    row("replan_plan", "seeds/replan_plan/good_holding_after_step_3.json", "ok: from step 4, held 'headphone'");
    row("replan_plan", "seeds/replan_plan/good_replan_cell_4242.json", "ok: from step 2, held ''");
    row("replan_plan", "seeds/replan_plan/good_session_form.json", "ok: no executed_prefix");
    row("replan_plan", "seeds/replan_plan/bad_hash.json", "error: refused: the first 1 steps of seed are not the executed steps");
    row("replan_plan", "seeds/replan_plan/bad_rotation.json", "error: seed: executed_prefix.tool_rotation: not a rotation");
    row("replan_plan", "seeds/replan_plan/bad_executed.json", "error: seed: executed_prefix.executed must be a whole number 0 to 200");
    row("replan_plan", "seeds/replan_plan/bad_steps_sha256_not_text.json", "error: seed: executed_prefix.steps_sha256 must be a SHA-256");
  }
  void the_first_targets_give_the_documented_outcome_on_their_seeds() {
    QFETCH(QString, target);
    QFETCH(QString, file);
    QFETCH(QString, outcome);
    const std::filesystem::path path = std::filesystem::path(GW_SOURCE_DIR) / "fuzz" / file.toStdString();
    QVERIFY2(std::filesystem::is_regular_file(path), path.string().c_str());
    const std::string bytes = readAll(path);
    const std::string got = outcomeOf(target.toStdString(), bytes);
    qInfo("%s: %s", qPrintable(file), got.substr(0, 300).c_str());
    QVERIFY2(QString::fromStdString(got).contains(outcome), got.c_str());
    QCOMPARE(targets().at(target.toStdString())(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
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

GW_TEST_GUILESS_MAIN(FuzzRegressionsTest)

}  // namespace fuzz_regressions_test

#include "fuzz_regressions_test.moc"
