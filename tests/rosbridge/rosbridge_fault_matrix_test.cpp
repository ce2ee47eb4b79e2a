// The fault matrix of the robot link: one row per fault of a rosbridge robot on 127.0.0.1 (the
// link dropped before the start, mid-plan, after the last step; a NACK of the start; a late
// acknowledgement; duplicate statuses; statuses out of order; statuses for another approval; a
// service_response nested 100,000 deep) and the handling expected of the executor: how the run
// ends, whether a stop is published, how many steps count as done and how many statuses are
// ignored (and logged). A run never ends on a status that is not in order for its approval.
#include "rosbridge/rosbridge_executor.h"

#include <QSignalSpy>
#include <QtTest>

#include "plan/plan.h"
#include "robot/approval.h"
#include "support/rosbridge_test_server.h"
#include "support/test_main.h"

namespace rosbridge_fault_matrix_test {

using namespace gw;
using rosbridge::RosbridgeClient;
using rosbridge::RosbridgeExecutor;
using rosbridge::RosbridgeExecutorSettings;
using robot::ExecutionEvent;
using Kind = robot::ExecutionEvent::Kind;

namespace {

enum class Fault {
  DropBeforeStart, DropMidPlan, DropAfterLastStep, Nack, LateAck, DuplicateStatus, OutOfOrderStatus,
  StatusForAnotherApproval, DeepServiceResponse
};

plan::Plan fourSteps() {
  const nlohmann::json j = {{"task_steps",
                             {{{"step_id", "1"}, {"action", "move_to([0.40, 0.10, 0.20])"}},
                              {{"step_id", "2"}, {"action", "grasp('mug', force=5)"}},
                              {{"step_id", "3"}, {"action", "move_to([0.30, -0.20, 0.25])"}},
                              {{"step_id", "4"}, {"action", "release()"}}}}};
  return std::move(plan::planFromJson(j).value());
}

struct Rig {
  test::RosbridgeTestServer server;
  robot::ExecutionAuthority authority;
  std::unique_ptr<RosbridgeClient> client;
  std::unique_ptr<RosbridgeExecutor> executor;
  std::vector<ExecutionEvent> events;
  std::vector<QString> lines;
  plan::Plan plan = fourSteps();
  robot::Approval approval;

  bool start(RosbridgeExecutorSettings settings) {
    if (!server.listen()) return false;
    rosbridge::RosbridgeClientSettings cs;
    cs.initialBackoffMs = 50;
    client = std::make_unique<RosbridgeClient>(cs);
    executor = std::make_unique<RosbridgeExecutor>(*client, authority, settings);
    QObject::connect(executor.get(), &RosbridgeExecutor::progressed, [this](const ExecutionEvent& e) { events.push_back(e); });
    QObject::connect(executor.get(), &RosbridgeExecutor::statusLine, [this](const QString& l) { lines.push_back(l); });
    QObject::connect(client.get(), &RosbridgeClient::statusLine, [this](const QString& l) { lines.push_back(l); });
    client->connectTo(server.url());
    if (!QTest::qWaitFor([&] { return client->isConnected(); }, 5000)) return false;
    if (!QTest::qWaitFor([&] { return server.isSubscribed("/groundwork/status"); }, 5000)) return false;
    auto a = robot::makeApproval(plan, std::string(64, 'a'), "scene.json", "tester");
    if (!a) return false;
    approval = *a;
    authority.grant(approval);
    return true;
  }
  bool terminal() const { return !events.empty() && robot::isTerminal(events.back().kind); }
  int count(Kind k) const { return int(std::count_if(events.begin(), events.end(), [k](const auto& e) { return e.kind == k; })); }
  bool started() const { return count(Kind::Started) > 0; }
  // The robot's status, and a wait until the executor has read it (it logs what it ignores).
  void status(const std::string& id, const std::string& step, const std::string& state) {
    const std::size_t before = events.size() + lines.size();
    server.publishStatus(id, step, state);
    (void)QTest::qWaitFor([&] { return events.size() + lines.size() > before; }, 2000);
  }
  void runAll(int from = 1) {
    for (int s = from; s <= 4; ++s) {
      status(approval.id, std::to_string(s), "running");
      status(approval.id, std::to_string(s), "done");
    }
    status(approval.id, "", "finished");
  }
};

}  // namespace


class RosbridgeFaultMatrixTest : public QObject {
  Q_OBJECT

 private slots:
  void each_fault_is_handled_as_its_row_says_data();
  void each_fault_is_handled_as_its_row_says();
};

void RosbridgeFaultMatrixTest::each_fault_is_handled_as_its_row_says_data() {
  QTest::addColumn<Fault>("fault");
  QTest::addColumn<Kind>("end");
  QTest::addColumn<QString>("message");
  QTest::addColumn<bool>("stopPublished");
  QTest::addColumn<int>("stepsDone");
  QTest::addColumn<int>("ignored");  // statuses ignored and logged; -1: not counted
  QTest::newRow("drop before start") << Fault::DropBeforeStart << Kind::LinkLost << "before the first step began" << false << 0 << -1;
  QTest::newRow("drop mid-plan") << Fault::DropMidPlan << Kind::LinkLost << "after step 2 was done" << false << 2 << -1;
  QTest::newRow("drop after the last step") << Fault::DropAfterLastStep << Kind::LinkLost << "after step 4 was done" << false << 4 << -1;
  QTest::newRow("NACK of the start") << Fault::Nack << Kind::Stopped << "did not start" << true << 0 << -1;
  QTest::newRow("late acknowledgement") << Fault::LateAck << Kind::Stopped << "no acknowledgement" << true << 0 << -1;
  QTest::newRow("duplicate statuses") << Fault::DuplicateStatus << Kind::Finished << "finished on the robot" << false << 4 << 2;
  QTest::newRow("statuses out of order") << Fault::OutOfOrderStatus << Kind::Finished << "finished on the robot" << false << 4 << 4;
  QTest::newRow("statuses for another approval") << Fault::StatusForAnotherApproval << Kind::Finished << "finished on the robot" << false << 4 << 3;
  QTest::newRow("service_response nested 100000 deep") << Fault::DeepServiceResponse << Kind::Finished << "finished on the robot" << false << 4 << -1;
}

void RosbridgeFaultMatrixTest::each_fault_is_handled_as_its_row_says() {
  QFETCH(Fault, fault);
  QFETCH(Kind, end);
  QFETCH(QString, message);
  QFETCH(bool, stopPublished);
  QFETCH(int, stepsDone);
  QFETCH(int, ignored);
  Rig rig;
  RosbridgeExecutorSettings settings;
  settings.ackTimeoutMs = fault == Fault::LateAck ? 200 : 10000;
  QVERIFY(rig.start(settings));
  const bool manual = fault == Fault::DuplicateStatus || fault == Fault::OutOfOrderStatus ||
                      fault == Fault::StatusForAnotherApproval || fault == Fault::DeepServiceResponse;
  switch (fault) {
    case Fault::DropBeforeStart: rig.server.setArm(test::ArmScript::IgnoreCalls); break;
    case Fault::DropMidPlan: rig.server.setArm(test::ArmScript::DropAfterStep, 2); break;
    case Fault::DropAfterLastStep: rig.server.setArm(test::ArmScript::DropAfterStep, 4); break;
    case Fault::Nack: rig.server.setArm(test::ArmScript::NoServices); break;
    case Fault::LateAck:
      rig.server.setArm(test::ArmScript::SlowAck);
      rig.server.slowAckMs = 3000;
      break;
    default:  // the test plays the robot: the start is acknowledged, no status comes by itself
      rig.server.setArm(test::ArmScript::SlowAck);
      rig.server.slowAckMs = 600000;
      break;
  }
  if (fault == Fault::DeepServiceResponse) {
    // Before the plan: a hostile frame nested 100,000 deep is dropped with a message.
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    const std::size_t lines = rig.lines.size();
    rig.server.sendRaw(QString::fromStdString(R"({"op": "service_response", "id": "x", "result": true, "values": )" +
                                              deep + "}"));
    QVERIFY(QTest::qWaitFor([&] { return rig.lines.size() > lines; }, 5000));
    QVERIFY2(rig.lines.back().contains("nested more than"), qPrintable(rig.lines.back()));
    QVERIFY(rig.client->isConnected());
  }
  rig.executor->execute(rig.plan, rig.approval.id);
  if (fault == Fault::DropBeforeStart) {
    QVERIFY(QTest::qWaitFor([&] { return rig.server.count("call_service", "/groundwork/start") == 1; }, 5000));
    rig.server.dropConnections();
  }
  if (manual) {
    QVERIFY(QTest::qWaitFor([&] { return rig.started(); }, 5000));
    const std::string id = rig.approval.id;
    const std::string other(32, 'e');
    if (fault == Fault::DuplicateStatus) {
      rig.status(id, "1", "running");
      rig.status(id, "1", "running");  // a repeat of the step under way: not an event, not logged
      rig.status(id, "1", "done");
      rig.status(id, "1", "done");  // ignored
      rig.status(id, "2", "running");
      rig.status(id, "1", "done");  // ignored
      rig.status(id, "2", "done");
      rig.runAll(3);
    } else if (fault == Fault::OutOfOrderStatus) {
      rig.status(id, "3", "done");       // nothing has started
      rig.status(id, "", "finished");    // before any step: never the end of the run
      rig.status(id, "1", "running");
      rig.status(id, "3", "running");    // skips step 2
      rig.status(id, "", "finished");    // still before the last step
      QVERIFY(!rig.terminal());
      rig.status(id, "1", "done");
      rig.runAll(2);
    } else if (fault == Fault::StatusForAnotherApproval) {
      rig.status(other, "1", "running");
      rig.status(other, "", "finished");
      rig.status(id, "1", "running");
      rig.status(other, "1", "failed");
      QVERIFY(!rig.terminal());
      rig.status(id, "1", "done");
      rig.runAll(2);
    } else {
      rig.runAll();
    }
  }
  QVERIFY(QTest::qWaitFor([&] { return rig.terminal(); }, 10000));
  QCOMPARE(rig.events.back().kind, end);
  QVERIFY2(QString::fromStdString(rig.events.back().message).contains(message),
           rig.events.back().message.c_str());
  QCOMPARE(rig.count(Kind::StepDone), stepsDone);
  QCOMPARE(rig.count(Kind::Finished), end == Kind::Finished ? 1 : 0);
  if (ignored >= 0) {
    QCOMPARE(rig.executor->statusIgnored(), ignored);
    int logged = 0;
    for (const auto& l : rig.lines) logged += l.startsWith("ignored") ? 1 : 0;
    QCOMPARE(logged, ignored);
  }
  if (stopPublished) QTRY_VERIFY(rig.server.count("publish", "/groundwork/stop") >= 1);
  else QCOMPARE(rig.server.count("publish", "/groundwork/stop"), 0);
  // Never resumed: one plan and one start, whatever happened to the link.
  QCOMPARE(rig.server.count("publish", "/groundwork/plan"), 1);
  QVERIFY(rig.server.count("call_service", "/groundwork/start") <= 1);
}

GW_TEST_GUILESS_MAIN(RosbridgeFaultMatrixTest)

}  // namespace rosbridge_fault_matrix_test

#include "rosbridge_fault_matrix_test.moc"
