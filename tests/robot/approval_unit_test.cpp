// The approval unit (robot/approval_unit.h), one test per rule: each refusal is checked for its
// own reason, and each test starts from a fresh approval and a fresh ledger, so that no refusal
// can pass on an earlier test's "already used" (the forged-hash case fails on the hash, with the
// approval still unused in its ledger). The scene is a real scene.json beside a real PCD cloud.
#include "core/sha256.h"
#include "robot/approval_ledger.h"
#include "robot/approval_unit.h"
#include "robot/bound_plan.h"
#include "robot/operator_keys.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace approval_unit_test {

using namespace gw;
using nlohmann::json;

namespace {

const std::string kTmp = gw::test::scratchDir();

void writeText(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string pcd(const std::vector<std::array<double, 3>>& points) {
  std::string out = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                    std::to_string(points.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                    std::to_string(points.size()) + "\nDATA ascii\n";
  for (const auto& p : points)
    out += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  return out;
}

// A scene.json with a mug and a cloud file beside it (points far from any path of the plans here).
std::string writeScene(const std::string& dir, double mugX = 0.45) {
  std::filesystem::remove_all(dir);
  const json scene = {{"objects", {{{"name", "mug"}, {"label", 1}, {"marker_base", {mugX, 0.1, 0.087}}}}},
                      {"cloud", "cloud_base.pcd"}};
  writeText(dir + "/scene.json", scene.dump(2));
  writeText(dir + "/cloud_base.pcd", pcd({{-0.5, -0.5, 0.0}, {-0.6, -0.5, 0.0}}));
  return dir + "/scene.json";
}

plan::Plan planOf(const std::vector<std::string>& actions) {
  json j = {{"task_steps", json::array()}};
  for (std::size_t i = 0; i < actions.size(); ++i)
    j["task_steps"].push_back({{"step_id", std::to_string(i + 1)}, {"action", actions[i]}});
  auto p = plan::planFromJson(j);
  return p.ok() ? *p : plan::Plan{};
}

plan::Plan samplePlan() { return planOf({"move_to([0.5, 0.3, 0.2])", "move_to('mug')"}); }

std::unique_ptr<robot::ApprovalLedger> freshLedger(const std::string& name) {
  const std::string path = kTmp + "/ledgers/" + name + ".sqlite";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  auto l = robot::ApprovalLedger::open(path);
  return l.ok() ? std::move(l).value() : nullptr;
}

// One test's world: a scene on disk, a key folder, a fresh approval and a fresh ledger.
struct Fixture {
  std::string dir, scenePath, config;
  robot::BoundScene scene;
  plan::Plan plan = samplePlan();
  robot::Approval approval;
  std::unique_ptr<robot::ApprovalLedger> ledger;

  explicit Fixture(const std::string& name) {
    dir = kTmp + "/" + name;
    std::filesystem::remove_all(dir);  // keys and scenes of an earlier run are gone: the test reruns
    scenePath = writeScene(dir + "/scene");
    config = dir + "/config";
    auto s = robot::readBoundScene(scenePath);
    if (!s) qFatal("%s", s.error().c_str());
    scene = std::move(s).value();
    ledger = freshLedger(name);
    approval = approve();
  }

  robot::ApprovalRequest request() const {
    robot::ApprovalRequest r;
    r.plan = &plan;
    r.scene = &scene;
    r.arm = "panda";
    r.operatorName = "alice";
    r.configDir = config;
    return r;
  }
  robot::Approval approve() const {
    auto a = robot::approvePlan(request());
    if (!a) qFatal("%s", a.error().c_str());
    return *a;
  }
  robot::ExecutionRequest check(const robot::Approval& a) const {
    robot::ExecutionRequest r;
    r.plan = &plan;
    r.approval = &a;
    r.scene = &scene;
    r.arm = "panda";
    r.operatorsDir = config + "/operators";
    r.ledger = ledger.get();
    r.robot = "sim";
    return r;
  }
  bool used(const robot::Approval& a) const {
    auto u = ledger->used(a.id);
    return u.ok() && *u;
  }
};

#define REFUSED_FOR(result, phrase)                                                                   \
  do {                                                                                              \
    const auto& r_ = (result);                                                                      \
    QVERIFY2(!r_.ok(), "accepted, expected a refusal for: " phrase);                                \
    QVERIFY2(r_.error().find(phrase) != std::string::npos, r_.error().c_str());                     \
  } while (0)

}  // namespace

class ApprovalUnitTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { std::filesystem::create_directories(kTmp); }

  void the_scene_is_read_once_and_its_cloud_is_hashed() {
    const std::string path = writeScene(kTmp + "/read_once");
    auto s = robot::readBoundScene(path);
    QVERIFY2(s.ok(), s.ok() ? "" : s.error().c_str());
    QCOMPARE(s->sha256, sha256Hex(readText(path)));
    QCOMPARE(s->cloudSha256, sha256Hex(readText(kTmp + "/read_once/cloud_base.pcd")));
    QVERIFY(s->scene.cloud);
    QCOMPARE(s->scene.cloud->size(), std::size_t(2));
    writeText(kTmp + "/read_once/deep.json", "{\"objects\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
    REFUSED_FOR(robot::readBoundScene(kTmp + "/read_once/deep.json"), "nested more than");
    std::filesystem::remove(kTmp + "/read_once/cloud_base.pcd");
    REFUSED_FOR(robot::readBoundScene(path), "its cloud");
  }

  void an_approval_binds_plan_scene_cloud_settings_arm_and_operator() {
    Fixture f("binds");
    const robot::Approval& a = f.approval;
    QCOMPARE(a.version, 2);
    QCOMPARE(a.sceneSha256, f.scene.sha256);
    QCOMPARE(a.cloudSha256, f.scene.cloudSha256);
    QCOMPARE(a.cloudSha256.size(), std::size_t(64));
    QCOMPARE(a.sourceSha256, robot::planContentHash(f.plan));
    QCOMPARE(a.planSha256, robot::planContentHash(robot::boundPlan(f.plan, *robot::bindSteps(f.plan, f.scene.scene))));
    QCOMPARE(a.operatorName, std::string("alice"));
    QCOMPARE(a.arm, std::string("panda"));
    QVERIFY(a.signature.empty());  // no key in the fixture's folder
    auto back = robot::approvalFromJson(robot::toJson(a), "approval");
    QVERIFY(back.ok());
    QCOMPARE(back->cloudSha256, a.cloudSha256);
    json old = robot::toJson(a);
    old.erase("cloud_sha256");
    REFUSED_FOR(robot::approvalFromJson(old, "approval"), "cloud_sha256");
  }

  void a_checked_approval_runs_the_bound_plan_and_is_used_once() {
    Fixture f("runs_once");
    QVERIFY(!f.used(f.approval));
    auto c = robot::checkForExecution(f.check(f.approval));
    QVERIFY2(c.ok(), c.ok() ? "" : c.error().c_str());
    QCOMPARE(c->plan.steps[1].actionText, std::string("move_to([0.45, 0.1, 0.087])"));
    QCOMPARE(robot::planContentHash(c->plan), f.approval.planSha256);
    QVERIFY(f.used(f.approval));
    REFUSED_FOR(robot::checkForExecution(f.check(f.approval)), "was already used");
  }

  void approve_refuses_what_the_verifier_flags() {
    Fixture f("verifier");
    f.plan = planOf({"move_to([0.5, 0.3, 0.2])", "grasp('mug', force=40)"});
    REFUSED_FOR(robot::approvePlan(f.request()), "not approved: the verifier reports");
    f.plan = planOf({"move_to('teapot')"});
    REFUSED_FOR(robot::approvePlan(f.request()), "teapot");
  }

  void approve_refuses_no_operator_and_a_validity_out_of_range() {
    Fixture f("approve_inputs");
    auto r = f.request();
    r.operatorName = " ";
    REFUSED_FOR(robot::approvePlan(r), "operator's name");
    r = f.request();
    r.validForS = 0;
    REFUSED_FOR(robot::approvePlan(r), "valid for 1 s to 7 days");
    r.validForS = 8 * 24 * 3600;
    REFUSED_FOR(robot::approvePlan(r), "valid for 1 s to 7 days");
  }

  void a_forged_plan_hash_is_refused_on_the_hash() {
    Fixture f("forged_hash");  // a fresh approval in a fresh ledger: nothing was used before
    robot::Approval forged = f.approval;
    forged.planSha256 = std::string(64, '0');
    const auto r = robot::checkForExecution(f.check(forged));
    REFUSED_FOR(r, "bound plan's content hash");
    QVERIFY2(r.error().find("already used") == std::string::npos, r.error().c_str());
    QVERIFY(!f.used(forged));  // a refusal uses nothing up: the honest approval still runs
    QVERIFY(robot::checkForExecution(f.check(f.approval)).ok());
  }

  // An approval written for a plan the verifier flags (every binding computed right, the way a
  // hand-made or older build's approval file could be) does not run: the check verifies again.
  void an_approval_of_a_plan_the_verifier_flags_is_refused() {
    Fixture f("unverified_plan");
    f.plan = planOf({"move_to([0.5, 0.3, 0.2], speed=5)", "move_to('mug')"});
    robot::ApprovalBinding binding;
    binding.scene = &f.scene.scene;
    binding.settingsSha256 = robot::approvalSettingsSha256(plan::toJson(plan::VerifierSettings{}));
    binding.arm = "panda";
    binding.cloudSha256 = f.scene.cloudSha256;
    auto a = robot::makeBoundApproval(f.plan, f.scene.sha256, f.scene.path, "alice", binding);
    QVERIFY2(a.ok(), a.ok() ? "" : a.error().c_str());
    REFUSED_FOR(robot::checkForExecution(f.check(*a)), "refused: the verifier now reports 1 finding(s), the first: step 1 [speed_out_of_range]");
    QVERIFY(!f.used(*a));
    // approvePlan itself never gives it.
    REFUSED_FOR(robot::approvePlan(f.request()), "not approved: the verifier reports 1 finding(s)");
  }

  void an_edited_plan_is_refused() {
    Fixture f("edited_plan");
    f.plan = planOf({"move_to([0.5, 0.3, 0.25])", "move_to('mug')"});
    REFUSED_FOR(robot::checkForExecution(f.check(f.approval)), "the plan changed after approval");
    f.plan = planOf({"move_to([0.5, 0.3, 0.2])"});
    REFUSED_FOR(robot::checkForExecution(f.check(f.approval)), "the plan changed after approval");
    QVERIFY(!f.used(f.approval));
  }

  void another_scene_file_is_refused() {
    Fixture f("other_scene");
    writeText(f.scenePath, readText(f.scenePath) + " ");
    auto other = robot::readBoundScene(f.scenePath);
    QVERIFY(other.ok());
    f.scene = std::move(other).value();
    REFUSED_FOR(robot::checkForExecution(f.check(f.approval)), "is not the scene (frame)");
  }

  void another_obstacle_cloud_beside_the_same_scene_is_refused() {
    Fixture f("other_cloud");
    writeText(f.dir + "/scene/cloud_base.pcd", pcd({{-0.5, -0.5, 0.0}, {0.5, 0.3, 0.15}}));
    auto other = robot::readBoundScene(f.scenePath);
    QVERIFY(other.ok());
    QCOMPARE(other->sha256, f.scene.sha256);  // scene.json is byte for byte the approved one
    f.scene = std::move(other).value();
    REFUSED_FOR(robot::checkForExecution(f.check(f.approval)), "is not the cloud approval");
    QVERIFY(!f.used(f.approval));
  }

  void a_plan_that_reads_differently_is_refused() {
    Fixture f("reads_differently");
    robot::Approval a = f.approval;
    a.boundSteps[1]["canonical"] = "move_to([0, 0, 0])";
    REFUSED_FOR(robot::checkForExecution(f.check(a)), "reads differently");
    // The same plan text over a scene where the mug moved binds other coordinates.
    Fixture g("reads_differently_moved");
    const std::string text = readText(g.scenePath);
    g.scene = robot::boundSceneInMemory(plan::sceneFromJson(json::parse(text), "", false).value(), text, "");
    g.scene.scene.objects[0].marker.x() = 0.46;
    g.scene.cloudSha256 = g.approval.cloudSha256;
    REFUSED_FOR(robot::checkForExecution(g.check(g.approval)), "reads differently");
  }

  void other_settings_or_another_arm_are_refused() {
    Fixture f("settings_arm");
    auto r = f.check(f.approval);
    r.settings.maxForceN = 20;
    REFUSED_FOR(robot::checkForExecution(r), "verifier settings");
    r = f.check(f.approval);
    r.arm = "none";
    REFUSED_FOR(robot::checkForExecution(r), "is not the arm");
    QVERIFY(!f.used(f.approval));
  }

  void an_expired_or_future_approval_is_refused() {
    Fixture f("expiry");
    auto r = f.check(f.approval);
    r.nowEpochS = *robot::parseUtc(f.approval.expiresAt) + 1;
    REFUSED_FOR(robot::checkForExecution(r), "expired at");
    r.nowEpochS = *robot::parseUtc(f.approval.approvedAt) - 3600;
    REFUSED_FOR(robot::checkForExecution(r), "in the future");
    robot::Approval old = f.approval;
    old.version = 1;
    REFUSED_FOR(robot::checkForExecution(f.check(old)), "older format");
  }

  void once_keys_exist_an_unsigned_approval_is_refused_unless_allowed() {
    Fixture f("unsigned");
    QVERIFY(robot::createOperatorKey(f.dir + "/bob_config", "bob").ok());
    std::filesystem::create_directories(f.config + "/operators");
    std::filesystem::copy_file(f.dir + "/bob_config/operators/bob.pub", f.config + "/operators/bob.pub");
    REFUSED_FOR(robot::checkForExecution(f.check(f.approval)), "is not signed, and operators' keys exist");
    QVERIFY(!f.used(f.approval));
    auto r = f.check(f.approval);
    r.allowUnsigned = true;
    QVERIFY(robot::checkForExecution(r).ok());
    // Without any trusted key an unsigned approval runs, unless a signature is required.
    Fixture g("unsigned_no_keys");
    auto q = g.check(g.approval);
    q.requireSignature = true;
    REFUSED_FOR(robot::checkForExecution(q), "--require-signature");
    QVERIFY(robot::checkForExecution(g.check(g.approval)).ok());
  }

  void a_signed_approval_runs_and_a_removed_signature_or_edited_expiry_does_not() {
    Fixture f("signed");
    QVERIFY(robot::createOperatorKey(f.config, "alice").ok());
    const robot::Approval a = f.approve();
    QVERIFY(!a.signature.empty());
    robot::Approval stripped = a;
    stripped.signature.clear();
    stripped.signatureKey.clear();
    REFUSED_FOR(robot::checkForExecution(f.check(stripped)), "is not signed");
    robot::Approval later = a;
    later.expiresAt = "2099-01-01T00:00:00Z";
    REFUSED_FOR(robot::checkForExecution(f.check(later)), "does not match its contents");
    QVERIFY(!f.used(a));
    auto ok = robot::checkForExecution(f.check(a));
    QVERIFY2(ok.ok(), ok.ok() ? "" : ok.error().c_str());
  }

  void a_key_signs_only_for_its_own_operator() {
    Fixture f("own_key");
    QVERIFY(robot::createOperatorKey(f.config, "bob").ok());  // this machine's key is bob's
    REFUSED_FOR(robot::approvePlan(f.request()), "is bob's, not alice's");
    // bob signs an approval in alice's name with his own key, past approve's check.
    robot::Approval a = f.approval;
    auto sig = robot::signMessage(robot::operatorKeyFiles(f.config, "").privateKey, robot::approvalSigningText(a));
    QVERIFY(sig.ok());
    a.signatureKey = sig->publicKeyHex;
    a.signature = sig->valueHex;
    REFUSED_FOR(robot::checkForExecution(f.check(a)), "signed with bob's key");
    // A key nobody here trusts.
    const std::string mallory = f.dir + "/mallory";
    QVERIFY(robot::createOperatorKey(mallory, "mallory").ok());
    robot::Approval m = f.approval;
    auto msig = robot::signMessage(robot::operatorKeyFiles(mallory, "").privateKey, robot::approvalSigningText(m));
    QVERIFY(msig.ok());
    m.signatureKey = msig->publicKeyHex;
    m.signature = msig->valueHex;
    REFUSED_FOR(robot::checkForExecution(f.check(m)), "not among the trusted");
    QVERIFY(!f.used(a) && !f.used(m));
  }

  void signing_required_without_a_key_is_refused() {
    Fixture f("sign_required");
    auto r = f.request();
    r.signing = robot::Signing::Required;
    REFUSED_FOR(robot::approvePlan(r), "no operator key");
  }

  void the_ledger_is_per_user_and_survives_reopening() {
    const QByteArray saved = qgetenv("XDG_DATA_HOME");
    qputenv("XDG_DATA_HOME", QByteArray::fromStdString(kTmp + "/xdg_data"));
    QCOMPARE(robot::defaultLedgerPath(), kTmp + "/xdg_data/groundwork/approvals.sqlite");
    qputenv("XDG_DATA_HOME", saved);
    Fixture f("ledger_reopen");
    QVERIFY(robot::checkForExecution(f.check(f.approval)).ok());
    const std::string path = f.ledger->path();
    f.ledger.reset();
    auto again = robot::ApprovalLedger::open(path);
    QVERIFY(again.ok());
    f.ledger = std::move(again).value();
    REFUSED_FOR(robot::checkForExecution(f.check(f.approval)), "was already used");
  }

  void four_concurrent_checks_of_one_approval_let_one_through() {
    Fixture f("concurrent");
    const std::string path = f.ledger->path();
    std::atomic<int> accepted{0}, refusedAsUsed{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&] {
        auto ledger = robot::ApprovalLedger::open(path);
        if (!ledger) return;
        auto r = f.check(f.approval);
        r.ledger = ledger->get();
        auto c = robot::checkForExecution(r);
        if (c.ok()) ++accepted;
        else if (c.error().find("was already used") != std::string::npos) ++refusedAsUsed;
      });
    for (auto& t : threads) t.join();
    QCOMPARE(accepted.load(), 1);
    QCOMPARE(refusedAsUsed.load(), 3);
  }
};

GW_TEST_GUILESS_MAIN(ApprovalUnitTest)

}  // namespace approval_unit_test

#include "approval_unit_test.moc"
