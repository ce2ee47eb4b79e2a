// The commands of the evaluation and data workflow end to end, as a user runs them, each output
// checked against something the command did not compute: `worldgen`'s depth and labels against
// its truth through OpenCV and the pinhole model by hand, `eval`'s cells against `worldgen`'s
// bytes and its ROUGE-L against a hand count, `export-slm-dataset`'s examples against the session
// `plan` wrote and the limits the prompt states, `screenshot` read back with OpenCV, and `gui`'s
// autosaved plan against `plan`'s.
#include "support/groundwork_process.h"
#include "support/test_main.h"

#include <QElapsedTimer>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>
#include <QSet>
#include <QtTest>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <Eigen/Geometry>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace workflow_cli_test {

namespace {

using gw::test::groundwork;
using gw::test::readJson;
using gw::test::Run;
using nlohmann::json;

const char* kMugTask = "pick up the mug and place it at [0.4, 0.2, 0.1]";

QString freshDir(const QString& name) {
  const QString dir = gw::test::tmpPath(name);
  std::filesystem::remove_all(dir.toStdString());
  return dir;
}

std::string slurp(const QString& path) {
  std::ifstream in(path.toStdString(), std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Eigen::Matrix4d matrixOf(const json& rows) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = rows.at(r).at(c).get<double>();
  return m;
}

// The plan a supervisor example shows: the JSON between "The planner's plan:" and the answer format.
json planInExample(const std::string& input) {
  const std::string open = "The planner's plan:\n", close = "\n\nAnswer with";
  const auto a = input.find(open), b = input.find(close);
  if (a == std::string::npos || b == std::string::npos || b < a) return json();
  return json::parse(input.substr(a + open.size(), b - a - open.size()), nullptr, false);
}

std::vector<std::string> actionsOf(const json& plan) {
  std::vector<std::string> out;
  if (!plan.is_object()) return out;  // an autosave before the loop's plan holds none (null)
  for (const auto& s : plan.value("task_steps", json::array())) out.push_back(s.value("action", std::string()));
  return out;
}

}  // namespace

class WorkflowCliTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    // The archive and the ledger of every run below: the test's own, never the user's.
    qputenv("XDG_DATA_HOME", gw::test::tmpPath("xdg_data").toUtf8());
    qputenv("XDG_CONFIG_HOME", gw::test::tmpPath("xdg_config").toUtf8());
  }

  // Each labelled pixel, its depth read by OpenCV and back-projected by hand with the scene's
  // intrinsics and camera_to_base, lies on its object: inside the truth's extent of that object.
  // The label counts are the truth's pixel counts, and the same seed writes the same bytes.
  void worldgen_writes_depth_and_labels_that_agree_with_its_truth() {
    const QString dir = freshDir("worldgen"), again = freshDir("worldgen_again");
    Run r = groundwork({"worldgen", "--task", "2", "--seed", "5", "--out", dir});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const json scene = readJson(dir + "/scene.json"), truth = readJson(dir + "/truth.json");
    QCOMPARE(QString::fromStdString(scene["task"].get<std::string>()),
             QString::fromStdString(truth["task_text"].get<std::string>()));
    const cv::Mat depth = cv::imread((dir + "/depth.png").toStdString(), cv::IMREAD_UNCHANGED);
    const cv::Mat labels = cv::imread((dir + "/labels.png").toStdString(), cv::IMREAD_UNCHANGED);
    QCOMPARE(depth.type(), CV_16UC1);
    QCOMPARE(labels.type(), CV_8UC1);
    QCOMPARE(depth.cols, 640);
    QCOMPARE(depth.rows, 480);
    const double scale = scene["input"]["depth_scale"].get<double>();
    const auto K = scene["input"]["intrinsics"].get<std::vector<double>>();  // fx, fy, cx, cy
    QCOMPARE(K.size(), std::size_t(4));
    const Eigen::Matrix4d cameraToBase = matrixOf(scene["camera_to_base"]);
    QCOMPARE(scene["objects"].size(), truth["objects"].size());
    for (const auto& object : truth["objects"]) {
      const int label = object["label"].get<int>();
      const Eigen::Vector3d lo(object["extent"]["min"][0].get<double>(), object["extent"]["min"][1].get<double>(),
                               object["extent"]["min"][2].get<double>());
      const Eigen::Vector3d hi(object["extent"]["max"][0].get<double>(), object["extent"]["max"][1].get<double>(),
                               object["extent"]["max"][2].get<double>());
      int pixels = 0, inside = 0;
      for (int v = 0; v < labels.rows; ++v)
        for (int u = 0; u < labels.cols; ++u) {
          if (labels.at<std::uint8_t>(v, u) != label) continue;
          ++pixels;
          const double z = depth.at<std::uint16_t>(v, u) / scale;
          const Eigen::Vector4d camera((u - K[2]) * z / K[0], (v - K[3]) * z / K[1], z, 1.0);
          const Eigen::Vector3d p = (cameraToBase * camera).head<3>();
          // 5 mm: the depth's 0.2 mm steps and the extent's rounding to 0.1 mm, with room to spare.
          if ((p.array() >= lo.array() - 0.005).all() && (p.array() <= hi.array() + 0.005).all()) ++inside;
        }
      const std::string name = object["name"].get<std::string>();
      QVERIFY2(pixels == object["pixels"].get<int>(), (name + ": " + std::to_string(pixels) + " labelled pixels").c_str());
      QVERIFY2(inside == pixels, (name + ": " + std::to_string(pixels - inside) + " pixels off the object").c_str());
    }
    r = groundwork({"worldgen", "--task", "2", "--seed", "5", "--out", again});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    for (const char* f : {"rgb.png", "depth.png", "labels.png", "truth.json"})
      QVERIFY2(slurp(dir + "/" + f) == slurp(again + "/" + f), f);
  }

  // One grounded trial of task 1 (seed 3). Its cell is the one `worldgen` writes for the same task
  // and seed, byte for byte. ROUGE-L by hand: the reference plan's ten steps are above headphone,
  // headphone, grasp, above headphone, rotate, free, above hook, hook, release, free; the offline
  // planner's nine are the same without the rotate, all in order, so LCS = 9, precision 9/9,
  // recall 9/10 and F = 2 * 9 / (9 + 10) = 18/19. The table and results.json repeat the trial.
  void eval_scores_a_trial_as_its_cell_and_a_hand_count_say() {
    const QString out = freshDir("eval"), cell = freshDir("eval_cell");
    Run r = groundwork({"eval", "--tasks", "1", "--trials", "1", "--seed", "3", "--jobs", "1", "--paper", "", "--out", out},
                       120000);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = groundwork({"worldgen", "--task", "1", "--seed", "3", "--out", cell});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    for (const char* f : {"rgb.png", "depth.png", "labels.png", "truth.json"})
      QVERIFY2(slurp(out + "/cells/task1_seed3/" + f) == slurp(cell + "/" + f), f);

    const json truth = readJson(cell + "/truth.json");
    QCOMPARE(truth["reference_plan"]["task_steps"].size(), std::size_t(10));
    const json trial = readJson(out + "/trials/task1_seed3_grounded.json");
    QVERIFY(trial.is_object());
    QCOMPARE(trial["task_text"], truth["task_text"]);
    const std::vector<std::string> tokens = trial["tokens_plan"].get<std::vector<std::string>>();
    const std::vector<std::string> expected = {"move_to:above headphone", "move_to:headphone", "grasp",
                                               "move_to:above headphone", "move_to:free", "move_to:above hook",
                                               "move_to:hook", "release", "move_to:free"};
    QCOMPARE(tokens, expected);
    QVERIFY(std::abs(trial["rouge_l"].get<double>() - 18.0 / 19.0) < 1e-9);
    QCOMPARE(trial["outcome"].get<std::string>(), std::string("accepted"));
    QCOMPARE(trial["success"].get<bool>(), trial["truth"]["success"].get<bool>());
    // The session the trial names holds the plan those tokens came from: nine steps.
    const json session = readJson(QString::fromStdString(trial["session"].get<std::string>()));
    QCOMPARE(session["final_plan"]["task_steps"].size(), tokens.size());

    const json results = readJson(out + "/results.json");
    const json& row = results["table"]["grounded"]["task1"];
    QCOMPARE(row["n"].get<int>(), 1);
    QCOMPARE(row["rouge_l"].get<double>(), trial["rouge_l"].get<double>());
    QCOMPARE(row["miou"].get<double>(), trial["miou"].get<double>());
    QCOMPARE(row["tsr"].get<double>(), trial["success"].get<bool>() ? 1.0 : 0.0);
    const QString rowText = QStringLiteral("| grounded (measured, offline) | %1 | %2 | %3 | %4 |")
                                .arg(trial["miou"].get<double>(), 0, 'f', 3)
                                .arg(18.0 / 19.0, 0, 'f', 3)
                                .arg(trial["executability"].get<double>(), 0, 'f', 3)
                                .arg(row["tsr"].get<double>(), 0, 'f', 3);
    const QString table = QString::fromStdString(slurp(out + "/table.md"));
    QVERIFY2(table.contains(rowText), qPrintable(rowText + "\n" + table));
  }

  // `plan` archives one accepted round; `export-slm-dataset` writes it and one broken variant per
  // recipe, each as broken as its label says by the limits the example itself states (force at
  // most 10 N, the safe zone [0, 1] on each axis) and the archived plan `plan` wrote.
  void export_slm_dataset_writes_the_archived_round_and_labelled_variants() {
    const QString dir = freshDir("slm");
    const QString archive = dir + "/archive.sqlite", dataset = dir + "/dataset.jsonl";
    Run r = groundwork({"perceive", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"), "--out", dir});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = groundwork({"plan", "--scene", dir + "/scene.json", "--image", dir + "/annotated.png", "--task", kMugTask,
                    "--backend", "offline", "--archive", archive, "--out", dir});
    QVERIFY2(r.exitCode == 0 && r.out.contains("\"accepted\""), qPrintable(r.out + r.err));
    const std::vector<std::string> archived = actionsOf(readJson(dir + "/session.json")["final_plan"]);
    QVERIFY(archived.size() >= 4);

    r = groundwork({"export-slm-dataset", "--archive", archive, "--out", dataset, "--augment", "6", "--seed", "2"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const json stats = json::parse(r.out.toStdString(), nullptr, false);
    QCOMPARE(stats["sessions"].get<int>(), 1);
    QCOMPARE(stats["from_archive"].get<int>(), 1);
    QCOMPARE(stats["augmented"].get<int>(), 6);

    std::ifstream in(dataset.toStdString());
    QSet<QString> recipes;
    int lines = 0;
    for (std::string text; std::getline(in, text); ++lines) {
      const json line = json::parse(text, nullptr, false);
      QVERIFY(line.is_object());
      const std::string input = line["input"].get<std::string>();
      QVERIFY(input.find(std::string("Task: ") + kMugTask) != std::string::npos);
      QVERIFY(input.find("grip force at most 10 N") != std::string::npos);
      QVERIFY(input.find("x in [0, 1], y in [0, 1], z in [0, 1]") != std::string::npos);
      const std::vector<std::string> shown = actionsOf(planInExample(input));
      const json answer = json::parse(line["output"].get<std::string>(), nullptr, false);
      QVERIFY(answer.is_object());
      const std::string source = line["source"].get<std::string>();
      if (source == "archive") {
        QCOMPARE(shown, archived);
        QCOMPARE(line["error_types"], json::array({"none"}));
        continue;
      }
      QCOMPARE(source, std::string("augmented"));
      const std::string recipe = line["recipe"].get<std::string>();
      recipes.insert(QString::fromStdString(recipe));
      QVERIFY2(answer["Confidence"].get<double>() < 0.8, recipe.c_str());
      QVERIFY2(!answer["Suggestions"].empty(), recipe.c_str());
      const auto types = line["error_types"].get<std::vector<std::string>>();
      const auto has = [&](const char* t) { return std::find(types.begin(), types.end(), t) != types.end(); };
      if (recipe == "force_over_limit") {
        QVERIFY(has("parameter"));
        double force = 0;
        for (const auto& a : shown) {
          const auto m = QRegularExpression(QStringLiteral("force=([0-9.]+)")).match(QString::fromStdString(a));
          if (m.hasMatch()) force = std::max(force, m.captured(1).toDouble());
        }
        QVERIFY2(force > 10, std::to_string(force).c_str());
      } else if (recipe == "position_outside_workspace") {
        QVERIFY(has("parameter"));
        bool outside = false;
        const QRegularExpression move(QStringLiteral("move_to\\(\\[([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\\]\\)"));
        for (const auto& a : shown) {
          const auto m = move.match(QString::fromStdString(a));
          for (int i = 1; m.hasMatch() && i <= 3; ++i) outside |= m.captured(i).toDouble() < 0 || m.captured(i).toDouble() > 1;
        }
        QVERIFY(outside);
      } else if (recipe == "step_removed") {
        QVERIFY(has("logic"));
        QCOMPARE(shown.size(), archived.size() - 1);
      } else if (recipe == "step_added") {
        QVERIFY(has("logic"));
        QCOMPARE(shown.size(), archived.size() + 1);
      } else if (recipe == "grasp_release_swapped") {
        QVERIFY(has("logic"));
        const auto at = [&](const char* prefix) {
          return std::find_if(shown.begin(), shown.end(), [&](const std::string& a) { return a.rfind(prefix, 0) == 0; });
        };
        QVERIFY(at("release") < at("grasp"));
      }
    }
    QCOMPARE(lines, 7);
    QCOMPARE(recipes.size(), 6);
    // The same seed writes the same file.
    r = groundwork({"export-slm-dataset", "--archive", archive, "--out", dir + "/again.jsonl", "--augment", "6", "--seed", "2"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(slurp(dir + "/again.jsonl") == slurp(dataset));
  }

  // The window at the asked size with the loop run: OpenCV reads the PNG back at that size, the
  // loop's outcome is printed, and the picture is the workbench with the frame in it, not an empty
  // window (a photo gives thousands of distinct colours; an empty Qt window a few dozen).
  void screenshot_renders_the_workbench_at_its_size_after_the_loop() {
    const QString out = freshDir("screenshot") + ".png";
    const Run r = groundwork({"screenshot", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"), "--task",
                              kMugTask, "--backend", "offline", "--size", "1366x768", "--out", out});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains(QStringLiteral("1366x768, loop accepted")), qPrintable(r.out));
    const cv::Mat shot = cv::imread(out.toStdString(), cv::IMREAD_COLOR);
    QCOMPARE(shot.cols, 1366);
    QCOMPARE(shot.rows, 768);
    QSet<int> colours;
    for (int y = 0; y < shot.rows; y += 2)
      for (int x = 0; x < shot.cols; x += 2) {
        const cv::Vec3b c = shot.at<cv::Vec3b>(y, x);
        colours.insert(c[0] << 16 | c[1] << 8 | c[2]);
      }
    QVERIFY2(colours.size() > 2000, qPrintable(QString::number(colours.size())));
    const Run small = groundwork({"screenshot", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"),
                                  "--size", "200x100", "--out", out});
    QCOMPARE(small.exitCode, 2);
    QVERIFY2(small.err.contains("--size"), qPrintable(small.err));
  }

  // `groundwork gui FILE --run`: the window opens the sample, runs the loop on its task and
  // autosaves the session; the plan it holds is the one `groundwork plan` makes of the same frame
  // and task with the same planner. Bad options end with a message and exit status 2.
  void gui_opens_runs_and_autosaves_the_plan_that_plan_makes() {
    const QString dir = freshDir("gui_plan");
    Run r = groundwork({"perceive", "--scene", gw::test::sourcePath("resources/samples/mug_scene.json"), "--out", dir});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const json perceived = readJson(dir + "/scene.json");
    QVERIFY(perceived.is_object());
    const QString recovery = gw::test::tmpPath("xdg_data") + "/groundwork/groundwork/recovery/session.json";
    QFile::remove(recovery);
    QProcess gui;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    if (env.value("DISPLAY").isEmpty()) env.insert("QT_QPA_PLATFORM", "offscreen");
    gui.setProcessEnvironment(env);
    gui.start(QStringLiteral(GW_GROUNDWORK_BIN),
              {"gui", "--recover", "no", "--backend", "offline", "--run", gw::test::sourcePath("resources/samples/mug_scene.json")});
    QVERIFY2(gui.waitForStarted(10000), qPrintable(gui.errorString()));
    json saved;
    QElapsedTimer clock;
    clock.start();
    while (clock.elapsed() < 60000) {
      saved = readJson(recovery);
      if (saved.is_object() && saved.contains("plan") && !actionsOf(saved["plan"]).empty()) break;
      QTest::qWait(200);
    }
    gui.kill();
    gui.waitForFinished(10000);
    QVERIFY2(saved.is_object() && !actionsOf(saved["plan"]).empty(), qPrintable(QString::fromLocal8Bit(gui.readAllStandardError())));
    const std::string task = saved["task"].get<std::string>();
    QVERIFY(!task.empty());
    r = groundwork({"plan", "--scene", dir + "/scene.json", "--image", dir + "/annotated.png", "--task",
                    QString::fromStdString(task), "--backend", "offline", "--no-archive", "--out", dir});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(actionsOf(saved["plan"]), actionsOf(readJson(dir + "/session.json")["final_plan"]));

    for (const QStringList& bad : {QStringList{"gui", "--recover", "maybe"}, QStringList{"gui", "--run"},
                                   QStringList{"gui", "a.pcd", "b.png", "c.png"}}) {
      const Run refused = gw::test::groundworkWith({"QT_QPA_PLATFORM=offscreen"}, bad, 30000);
      QVERIFY2(refused.exitCode == 2 && !refused.err.trimmed().isEmpty(), qPrintable(bad.join(' ') + ": " + refused.err));
    }
  }
};

GW_TEST_GUILESS_MAIN(WorkflowCliTest)

}  // namespace workflow_cli_test

#include "workflow_cli_test.moc"
