// What an approval binds: canonical action texts read back to the same action, named targets
// resolved to the scene's coordinates, a step id cut inside a UTF-8 character hashed without an
// exception, expiry, and Ed25519 signatures (OpenSSL) that a forged approval cannot pass even
// when its hashes are computed correctly.
#include "robot/approval.h"
#include "robot/bound_plan.h"
#include "robot/operator_keys.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest>

#include <sys/stat.h>

#include <filesystem>

namespace approval_binding_test {

using namespace gw;
using nlohmann::json;

namespace {

const std::string kTmp = gw::test::scratchDir();

plan::Scene mugScene(double x = 0.45) {
  plan::Scene s;
  plan::SceneObject mug;
  mug.name = "mug";
  mug.marker = {x, 0.1, 0.087};
  s.objects = {mug};
  return s;
}

plan::Plan planOf(const std::vector<std::pair<json, std::string>>& steps) {
  json j = {{"task_steps", json::array()}};
  for (const auto& [id, action] : steps) j["task_steps"].push_back({{"step_id", id}, {"action", action}});
  auto p = plan::planFromJson(j);
  return p.ok() ? *p : plan::Plan{};
}

robot::Approval approvalFor(const plan::Plan& p, const plan::Scene& scene) {
  robot::ApprovalBinding b;
  b.scene = &scene;
  b.settingsSha256 = std::string(64, '5');
  b.arm = "panda";
  auto a = robot::makeBoundApproval(p, std::string(64, 'e'), "scene.json", "alice", b);
  return a.ok() ? *a : robot::Approval{};
}

}  // namespace

class ApprovalBindingTest : public QObject {
  Q_OBJECT

 private slots:
  void canonical_text_reads_back_as_the_same_action_data();
  void canonical_text_reads_back_as_the_same_action();
  void a_named_target_is_resolved_to_the_scene_coordinates();
  void an_unknown_named_target_is_refused();
  void a_step_id_cut_inside_a_utf8_character_hashes_without_an_exception();
  void an_approval_expires();
  void a_json_round_trip_keeps_every_binding();
  void a_signed_approval_verifies_and_any_edit_breaks_it();
  void a_forged_approval_with_correct_hashes_is_refused();
  void the_private_key_is_readable_only_by_the_user();
  void the_authority_refuses_each_change_with_its_reason();
};

void ApprovalBindingTest::canonical_text_reads_back_as_the_same_action_data() {
  QTest::addColumn<QString>("written");
  QTest::addColumn<QString>("canonical");
  QTest::newRow("fractions kept") << "move_to([0.45, 0.10, 0.30])" << "move_to([0.45, 0.1, 0.3])";
  QTest::newRow("many digits kept") << "move_to([0.4123456789, 0.1, 0.3])" << "move_to([0.4123456789, 0.1, 0.3])";
  QTest::newRow("force") << "grasp(force=2.5)" << "grasp(force=2.5)";
  QTest::newRow("object and force") << "grasp(\"mug\", 4)" << "grasp('mug', force=4)";
  QTest::newRow("release") << "release()" << "release()";
  QTest::newRow("yaw") << "rotate(90)" << "rotate(axis=[0, 0, 1], angle=90)";
  QTest::newRow("roll pitch yaw") << "rotate([10, 20, 30.5])" << "rotate(roll=10, pitch=20, yaw=30.5)";
  QTest::newRow("speed and approach") << "move_to([0.4, 0.2, 0.3], speed=0.25, approach='top')"
                                      << "move_to([0.4, 0.2, 0.3], speed=0.25, approach='top')";
}

void ApprovalBindingTest::canonical_text_reads_back_as_the_same_action() {
  QFETCH(QString, written);
  QFETCH(QString, canonical);
  const plan::Scene scene = mugScene();
  const auto bound = robot::bindSteps(planOf({{1, written.toStdString()}}), scene);
  QVERIFY2(bound.ok(), bound.ok() ? "" : bound.error().c_str());
  QCOMPARE(QString::fromStdString(bound->front().canonical), canonical);
  QCOMPARE(QString::fromStdString(bound->front().written), written);
}

void ApprovalBindingTest::a_named_target_is_resolved_to_the_scene_coordinates() {
  const plan::Scene scene = mugScene(0.45);
  const plan::Plan p = planOf({{1, "move_to('mug')"}, {2, "grasp('mug')"}});
  const auto bound = robot::bindSteps(p, scene);
  QVERIFY(bound.ok());
  QCOMPARE(bound->front().canonical, std::string("move_to([0.45, 0.1, 0.087])"));
  QVERIFY(bound->front().target.has_value());
  QCOMPARE(bound->front().target->x(), 0.45);
  const plan::Plan sent = robot::boundPlan(p, *bound);
  QVERIFY(sent.steps.front().parse.action->position.has_value());
  QCOMPARE(sent.steps.front().actionText, std::string("move_to([0.45, 0.1, 0.087])"));
  // The same plan over a scene where the mug moved binds other coordinates: another hash.
  const plan::Scene moved = mugScene(0.46);
  QVERIFY(approvalFor(p, scene).planSha256 != approvalFor(p, moved).planSha256);
  QCOMPARE(approvalFor(p, scene).sourceSha256, approvalFor(p, moved).sourceSha256);
}

void ApprovalBindingTest::an_unknown_named_target_is_refused() {
  const auto bound = robot::bindSteps(planOf({{1, "move_to('teapot')"}}), mugScene());
  QVERIFY(!bound.ok());
  QVERIFY2(bound.error().find("teapot") != std::string::npos, bound.error().c_str());
}

void ApprovalBindingTest::a_step_id_cut_inside_a_utf8_character_hashes_without_an_exception() {
  // 63 ASCII bytes then 'é' (2 bytes): a cut at 64 bytes leaves half a character.
  const std::string id = std::string(63, 'a') + "\xc3\xa9";
  const plan::Plan p = planOf({{id, "release()"}});
  QCOMPARE(p.steps.size(), std::size_t(1));
  QCOMPARE(p.steps[0].id, std::string(63, 'a'));  // cut before the character, not inside it
  std::string a, b;
  plan::Plan cut = p, other = p;  // ids cut inside a character by anyone else
  cut.steps[0].id = std::string(63, 'a') + "\xc3";
  other.steps[0].id = std::string(63, 'a') + "\xc4";
  a = robot::planContentHash(cut);
  b = robot::planContentHash(other);
  QCOMPARE(a.size(), std::size_t(64));
  QVERIFY2(a != b, "two different cuts share a hash");
  const robot::Approval approval = approvalFor(cut, mugScene());
  QVERIFY(!approval.id.empty());
  QVERIFY(!robot::toJson(approval).dump(-1, ' ', false, json::error_handler_t::replace).empty());
}

void ApprovalBindingTest::an_approval_expires() {
  const robot::Approval a = approvalFor(planOf({{1, "release()"}}), mugScene());
  const auto approved = robot::parseUtc(a.approvedAt);
  const auto expires = robot::parseUtc(a.expiresAt);
  QVERIFY(approved && expires);
  QCOMPARE(*expires - *approved, double(robot::kDefaultApprovalValidityS));
  QVERIFY(robot::approvalExpired(a, *approved + 599).empty());
  QVERIFY(!robot::approvalExpired(a, *expires + 1).empty());
  QVERIFY(!robot::approvalExpired(a, *approved - 3600).empty());  // dated in the future
  robot::Approval broken = a;
  broken.expiresAt = "tomorrow";
  QVERIFY(!robot::approvalExpired(broken, *approved).empty());
}

void ApprovalBindingTest::a_json_round_trip_keeps_every_binding() {
  robot::Approval a = approvalFor(planOf({{1, "move_to('mug')"}}), mugScene());
  a.signatureKey = std::string(64, '1');
  a.signature = std::string(128, '2');
  auto back = robot::approvalFromJson(robot::toJson(a), "approval");
  QVERIFY2(back.ok(), back.ok() ? "" : back.error().c_str());
  QCOMPARE(robot::approvalSigningText(*back), robot::approvalSigningText(a));
  QCOMPARE(back->signature, a.signature);
  QCOMPARE(back->boundSteps, a.boundSteps);
  json wrong = robot::toJson(a);
  wrong["bound_steps"] = "none";
  QVERIFY(!robot::approvalFromJson(wrong, "approval").ok());
  wrong = robot::toJson(a);
  wrong["version"] = 3;
  QVERIFY(!robot::approvalFromJson(wrong, "approval").ok());
}

void ApprovalBindingTest::a_signed_approval_verifies_and_any_edit_breaks_it() {
  const std::string dir = kTmp + "/keys_sign";
  std::filesystem::remove_all(dir);
  auto pub = robot::createOperatorKey(dir, "alice");
  QVERIFY2(pub.ok(), pub.ok() ? "" : pub.error().c_str());
  QVERIFY(!robot::createOperatorKey(dir, "alice").ok());  // never overwritten
  robot::Approval a = approvalFor(planOf({{1, "move_to([0.4, 0.2, 0.3])"}}), mugScene());
  auto sig = robot::signMessage(robot::operatorKeyFiles(dir, "alice").privateKey, robot::approvalSigningText(a));
  QVERIFY2(sig.ok(), sig.ok() ? "" : sig.error().c_str());
  QCOMPARE(sig->publicKeyHex, *pub);
  QVERIFY(robot::verifySignature(*sig, robot::approvalSigningText(a)));
  const auto trusted = robot::trustedKeys(dir + "/operators");
  QCOMPARE(trusted.size(), std::size_t(1));
  QCOMPARE(trusted.front().publicKeyHex, *pub);
  for (auto edit : {+[](robot::Approval& x) { x.operatorName = "mallory"; },
                    +[](robot::Approval& x) { x.expiresAt = "2099-01-01T00:00:00Z"; },
                    +[](robot::Approval& x) { x.arm = "none"; },
                    +[](robot::Approval& x) { x.boundSteps[0]["canonical"] = "move_to([0.4, 0.2, 0.05])"; }}) {
    robot::Approval edited = a;
    edit(edited);
    QVERIFY(!robot::verifySignature(*sig, robot::approvalSigningText(edited)));
  }
}

void ApprovalBindingTest::a_forged_approval_with_correct_hashes_is_refused() {
  const std::string dir = kTmp + "/keys_forge";
  std::filesystem::remove_all(dir);
  QVERIFY(robot::createOperatorKey(dir, "alice").ok());
  const plan::Plan p = planOf({{1, "move_to([0.4, 0.2, 0.3])"}});
  const robot::Approval honest = approvalFor(p, mugScene());
  // The forger computes every hash right for a plan of their own, keeps alice's name, and signs
  // with a key of their own, or copies alice's signature from another approval.
  const plan::Plan theirs = planOf({{1, "move_to([0.4, 0.2, 0.01])"}});
  robot::Approval forged = approvalFor(theirs, mugScene());
  QCOMPARE(forged.planSha256, robot::planContentHash(robot::boundPlan(theirs, *robot::bindSteps(theirs, mugScene()))));
  const std::string mallory = kTmp + "/keys_mallory";
  std::filesystem::remove_all(mallory);
  QVERIFY(robot::createOperatorKey(mallory, "mallory").ok());
  auto theirSig = robot::signMessage(robot::operatorKeyFiles(mallory, "").privateKey, robot::approvalSigningText(forged));
  QVERIFY(theirSig.ok());
  QVERIFY(robot::verifySignature(*theirSig, robot::approvalSigningText(forged)));  // a valid signature...
  bool trusted = false;
  for (const auto& k : robot::trustedKeys(dir + "/operators")) trusted |= k.publicKeyHex == theirSig->publicKeyHex;
  QVERIFY2(!trusted, "...but not by a trusted operator");
  auto aliceSig = robot::signMessage(robot::operatorKeyFiles(dir, "").privateKey, robot::approvalSigningText(honest));
  QVERIFY(aliceSig.ok());
  QVERIFY(!robot::verifySignature(*aliceSig, robot::approvalSigningText(forged)));  // copied: fails
  robot::Signature garbage{aliceSig->publicKeyHex, std::string(128, '0')};
  QVERIFY(!robot::verifySignature(garbage, robot::approvalSigningText(honest)));
  QVERIFY(!robot::verifySignature({"zz", "yy"}, robot::approvalSigningText(honest)));
}

void ApprovalBindingTest::the_private_key_is_readable_only_by_the_user() {
  const std::string dir = kTmp + "/keys_mode";
  std::filesystem::remove_all(dir);
  QVERIFY(robot::createOperatorKey(dir, "bob").ok());
  const std::string key = robot::operatorKeyFiles(dir, "bob").privateKey;
  struct stat info {};
  QCOMPARE(::stat(key.c_str(), &info), 0);
  QCOMPARE(int(info.st_mode & 0777), 0600);
  QCOMPARE(::chmod(key.c_str(), 0644), 0);
  auto sig = robot::signMessage(key, "x");
  QVERIFY(!sig.ok());
  QVERIFY2(sig.error().find("other users") != std::string::npos, sig.error().c_str());
  QVERIFY(!robot::createOperatorKey(dir, "../evil").ok());
}

// The authority every executor asks before each message: one fresh authority per case, so no
// case passes on what an earlier one left (a revoked or replaced approval).
void ApprovalBindingTest::the_authority_refuses_each_change_with_its_reason() {
  const plan::Plan approved = planOf({{1, "move_to([0.4, 0.2, 0.3])"}, {2, "grasp('mug', force=5)"}});
  const auto a = robot::makeApproval(approved, std::string(64, 'e'), "scene.json", "alice");
  QVERIFY2(a.ok(), a.ok() ? "" : a.error().c_str());
  QCOMPARE(a->planSha256, robot::planContentHash(approved));
  QCOMPARE(robot::ExecutionAuthority().refusal(approved, a->id), std::string("nothing has been approved"));
  {
    robot::ExecutionAuthority authority;
    authority.grant(*a);
    QCOMPARE(authority.refusal(approved, a->id), std::string());
    QCOMPARE(robot::approvalMismatch(approved, *a), std::string());
  }
  {
    // Same step count, same ids, one action edited: only the content hash tells them apart.
    const plan::Plan edited = planOf({{1, "move_to([0.4, 0.2, 0.01])"}, {2, "grasp('mug', force=5)"}});
    QCOMPARE(edited.steps.size(), approved.steps.size());
    robot::ExecutionAuthority authority;
    authority.grant(*a);
    const std::string why = authority.refusal(edited, a->id);
    QVERIFY2(why.find("the plan changed after approval " + a->id + " was given (by alice at ") == 0, why.c_str());
    QCOMPARE(robot::approvalMismatch(edited, *a), why);
    // A step id renamed changes the hash too.
    const plan::Plan renamed = planOf({{1, "move_to([0.4, 0.2, 0.3])"}, {3, "grasp('mug', force=5)"}});
    QVERIFY(authority.refusal(renamed, a->id).find("the plan changed after approval") == 0);
  }
  {
    robot::ExecutionAuthority authority;
    authority.grant(*a);
    const std::string other(32, 'f');
    QCOMPARE(authority.refusal(approved, other),
             "approval " + other + " is not the one in force (" + a->id + ")");
  }
  {
    robot::ExecutionAuthority authority;
    authority.grant(*a);
    const auto before = authority.generation();
    authority.revoke("the mug was moved");
    QVERIFY(authority.generation() > before);
    QVERIFY(!authority.current());
    QCOMPARE(authority.refusal(approved, a->id), "approval " + a->id + " is stale: the mug was moved");
  }
}

GW_TEST_GUILESS_MAIN(ApprovalBindingTest)

}  // namespace approval_binding_test

#include "approval_binding_test.moc"
