// The session archive on real SQLite files: round trips, WAL mode, migrations from an older
// schema, refusal of newer or foreign files, the feedback cache and the image hash.
#include "archive/archive.h"
#include "archive/feedback_cache.h"
#include "archive/schema.h"
#include "archive/sqlite.h"
#include "core/files.h"
#include "core/sha256.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest>

#include <filesystem>

namespace archive_test {

using namespace gw;
using namespace gw::archive;

namespace {

const std::string kTmp = gw::test::scratchDir();

std::string fresh(const std::string& name) {
  const std::string path = kTmp + "/" + name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

IterationRow sampleIteration(int index) {
  IterationRow r;
  r.index = index;
  r.systemPrompt = "You plan robot actions.";
  r.prompt = "Round " + std::to_string(index) + ": hang the headphones on the stand";
  r.imageRef = "annotated.png";
  r.imageSha256 = sha256Hex("image bytes");
  r.backend = "offline";
  r.model = "groundwork-offline-planner";
  r.request = {{"messages", {{{"role", "user"}, {"content", r.prompt}}}}};
  r.rawReply = R"js({"task_steps": [{"step_id": 1, "action": "grasp(15)"}]})js";
  r.plan = nlohmann::json::parse(r.rawReply);
  r.findings = {{{"type", "parameter"}, {"kind", "force_above_fragile_limit"}, {"step_id", "1"},
                 {"message", "step 1: 15 N"}, {"suggestion", "use 4 N"}, {"confidence", 1.0}}};
  r.supervisor = {{"confidence", 0.2}, {"prompt_for_vlm", "use at most 5 N"}};
  r.latencyMs = 12.5;
  r.promptTokens = 100;
  r.completionTokens = 20;
  return r;
}

plan::Scene sceneWith(double mugX) {
  plan::Scene s;
  plan::SceneObject mug;
  mug.name = "Mug";
  mug.marker = {mugX, 0.5, 0.1};
  plan::SceneObject plate;
  plate.name = "plate";
  plate.marker = {0.6, 0.2, 0.02};
  s.objects = {plate, mug};
  return s;
}

}  // namespace

class ArchiveTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { QVERIFY(ensureDirectory(kTmp).ok()); }

  void sessions_iterations_and_decisions_round_trip() {
    const std::string path = fresh("round_trip.sqlite");
    auto archive = Archive::open(path);
    QVERIFY2(archive.ok(), archive.error().c_str());
    auto& a = **archive;
    QCOMPARE(*a.schemaVersion(), kSchemaVersion);
    auto id = a.beginSession({"hang the headphones", "scene.json", {{"objects", nlohmann::json::array()}},
                              {{"max_iterations", 5}}});
    QVERIFY2(id.ok(), id.error().c_str());
    QVERIFY(a.addIteration(*id, sampleIteration(1)).ok());
    QVERIFY(a.addIteration(*id, sampleIteration(2)).ok());
    QVERIFY(!a.addIteration(*id, sampleIteration(2)).ok());  // the index is unique per session
    QVERIFY(a.addOperatorDecision(*id, {2, "edit", {{"force", 15}}, {{"force", 4}}, "softer"}).ok());
    QVERIFY(!a.addOperatorDecision(*id, {2, "shrug", nullptr, nullptr, ""}).ok());
    QVERIFY(a.finishSession(*id, "accepted", "", {{"task_steps", nlohmann::json::array()}}).ok());
    QVERIFY(!a.finishSession(*id, "great", "", nullptr).ok());

    auto rows = a.iterations(*id);
    QVERIFY(rows.ok());
    QCOMPARE(rows->size(), std::size_t(2));
    const IterationRow want = sampleIteration(2);
    const IterationRow& got = (*rows)[1];
    QCOMPARE(got.prompt, want.prompt);
    QCOMPARE(got.rawReply, want.rawReply);
    QCOMPARE(got.plan, want.plan);
    QCOMPARE(got.findings, want.findings);
    QCOMPARE(got.supervisor, want.supervisor);
    QCOMPARE(got.imageSha256, want.imageSha256);
    QCOMPARE(got.latencyMs, 12.5);
    QCOMPARE(got.completionTokens, 20);
    auto session = a.session(*id);
    QVERIFY(session.ok());
    QCOMPARE(session->outcome, std::string("accepted"));
    QCOMPARE(session->iterations, 2);
    QCOMPARE(session->settings["max_iterations"].get<int>(), 5);
    auto decisions = a.operatorDecisions(*id);
    QVERIFY(decisions.ok());
    QCOMPARE(decisions->size(), std::size_t(1));
    QCOMPARE((*decisions)[0].after["force"].get<int>(), 4);
    QVERIFY(!a.session(*id + 100).ok());
  }

  void the_journal_is_write_ahead_and_the_file_checks_sound() {
    const std::string path = fresh("wal.sqlite");
    auto archive = Archive::open(path);
    QVERIFY(archive.ok());
    {
      auto mode = (*archive)->database().prepare("PRAGMA journal_mode");
      QVERIFY(mode.ok());
      QVERIFY(*mode->step());
      QCOMPARE(mode->text(0), std::string("wal"));
    }
    auto id = (*archive)->beginSession({"t", "", nullptr, nullptr});
    const Status added = (*archive)->addIteration(*id, sampleIteration(1));
    QVERIFY2(added.ok(), added.error().c_str());
    QVERIFY(std::filesystem::exists(path + "-wal"));
    QCOMPARE(*(*archive)->integrityCheck(), std::string("ok"));
  }

  void an_older_schema_is_migrated_keeping_its_data() {
    const std::string path = fresh("old.sqlite");
    {
      auto db = Database::open(path);
      QVERIFY(db.ok());
      QVERIFY(migrateTo(**db, 1).ok());
      QCOMPARE(*userVersion(**db), 1);
      QVERIFY((*db)->exec("INSERT INTO sessions(created_at, updated_at, task) VALUES"
                          "('2024-01-01T00:00:00Z', '2024-01-01T00:00:00Z', 'old task')").ok());
      QVERIFY(!(*db)->exec("SELECT * FROM feedback_cache").ok());
    }
    auto archive = Archive::open(path);
    QVERIFY2(archive.ok(), archive.error().c_str());
    QCOMPARE(*(*archive)->schemaVersion(), kSchemaVersion);
    auto sessions = (*archive)->sessions();
    QVERIFY(sessions.ok());
    QCOMPARE(sessions->size(), std::size_t(1));
    QCOMPARE(sessions->front().task, std::string("old task"));
    QVERIFY((*archive)->rememberCorrection("old task", nlohmann::json::array(),
                                           {"k", "text", nullptr, 0, 0}, 0).ok());
  }

  void a_newer_schema_or_a_foreign_file_is_refused_with_a_message() {
    const std::string newer = fresh("newer.sqlite");
    {
      auto db = Database::open(newer);
      QVERIFY(db.ok());
      QVERIFY((*db)->exec("PRAGMA user_version = 99").ok());
    }
    auto a = Archive::open(newer);
    QVERIFY(!a.ok());
    QVERIFY2(a.error().find("newer") != std::string::npos, a.error().c_str());
    const std::string foreign = fresh("foreign.sqlite");
    QVERIFY(writeFile(foreign, std::string(4096, 'x')).ok());
    auto b = Archive::open(foreign);
    QVERIFY(!b.ok());
    QVERIFY2(b.error().find("foreign.sqlite") != std::string::npos, b.error().c_str());
    auto c = Archive::open(kTmp);  // a folder
    QVERIFY(!c.ok());
  }

  void the_feedback_cache_offers_corrections_for_the_same_task_in_a_similar_scene() {
    const std::string path = fresh("cache.sqlite");
    auto archive = Archive::open(path);
    QVERIFY(archive.ok());
    auto& a = **archive;
    const auto here = sceneSignature(sceneWith(0.30));
    CachedCorrection force{"force_above_fragile_limit", "use at most 5 N on the headphone",
                           {{"dimension", "force"}, {"op", "<="}, {"value", 5}}, 0, 0};
    QVERIFY(a.rememberCorrection("Put the mug on the plate.", here, force, 0).ok());
    QVERIFY(a.rememberCorrection("put  the mug on the plate", here, force, 0).ok());
    CachedCorrection path2{"obstacle_clearance", "go over the bottle", nullptr, 0, 0};
    QVERIFY(a.rememberCorrection("put the mug on the plate", here, path2, 0).ok());

    auto near = a.lookupCorrections("PUT THE MUG ON THE PLATE", sceneSignature(sceneWith(0.33)));
    QVERIFY(near.ok());
    QCOMPARE(near->size(), std::size_t(2));
    QCOMPARE(near->front().text, force.text);  // learnt twice: offered first
    QCOMPARE(near->front().uses, 2);
    QCOMPARE(near->front().correction["value"].get<int>(), 5);
    QVERIFY(std::fabs(near->front().sceneDistance - 0.03) < 1e-9);
    QVERIFY(a.lookupCorrections("put the mug on the plate", sceneSignature(sceneWith(0.40)))->empty());
    QVERIFY(a.lookupCorrections("hang the mug", here)->empty());
    plan::Scene other = sceneWith(0.30);
    other.objects.pop_back();
    QVERIFY(a.lookupCorrections("put the mug on the plate", sceneSignature(other))->empty());
  }

  void task_keys_ignore_case_punctuation_and_articles() {
    QCOMPARE(taskKey("Hang the Headphones on a stand!"), std::string("hang headphones on stand"));
    QCOMPARE(taskKey("  hang   headphones, on stand "), std::string("hang headphones on stand"));
  }

  void image_hashes_are_sha256() {
    QCOMPARE(sha256Hex(""), std::string("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"));
    QCOMPARE(sha256Hex("abc"), std::string("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"));
    QCOMPARE(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
             std::string("248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"));
    QCOMPARE(sha256Hex(std::string(1000000, 'a')),
             std::string("cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"));
  }

  void the_default_archive_lives_under_the_user_data_folder() {
    qputenv("XDG_DATA_HOME", QByteArray(kTmp.c_str()) + "/xdg");
    QCOMPARE(defaultArchivePath(), kTmp + "/xdg/groundwork/archive.sqlite");
    auto a = Archive::open(defaultArchivePath());
    QVERIFY2(a.ok(), a.error().c_str());
    qunsetenv("XDG_DATA_HOME");
  }
};

GW_TEST_APPLESS_MAIN(ArchiveTest)

}  // namespace archive_test

#include "archive_test.moc"
