// The rosbridge executor against a scripted robot on 127.0.0.1: approved plans run to the end with
// the approval id on every message; unapproved, stale or edited plans send nothing; lost links,
// refusals, silent robots and operator stops end the run with a stop published. A run from a later
// step (execute --from-step) sends and follows only the steps from there, by their own ids.
#include "rosbridge/rosbridge_executor.h"

#include <QSignalSpy>
#include <QtTest>
#include <memory>
#include <vector>

#include "plan/plan.h"
#include "robot/approval.h"
#include "support/rosbridge_test_server.h"
#include "support/test_main.h"

namespace rosbridge_executor_test {

using namespace gw;
using rosbridge::RosbridgeClient;
using rosbridge::RosbridgeExecutor;
using rosbridge::RosbridgeExecutorSettings;
using rosbridge::RunStart;
using rosbridge::planMessage;
using robot::ExecutionEvent;
using Kind = robot::ExecutionEvent::Kind;

namespace {

plan::Plan pickAndPlace() {
  const nlohmann::json j = {{"task_steps",
                             {{{"step_id", "1"}, {"action", "move_to([0.40, 0.10, 0.20])"}},
                              {{"step_id", "2"}, {"action", "grasp('mug', force=5)"}},
                              {{"step_id", "3"}, {"action", "move_to([30cm, -20cm, 25cm])"}},
                              {{"step_id", "4"}, {"action", "release()"}}}}};
  auto p = plan::planFromJson(j);
  return std::move(p.value());
}

std::string payloadApproval(const nlohmann::json& stringMsg) {
  const auto j = nlohmann::json::parse(stringMsg.value("data", ""), nullptr, false);
  return j.is_object() ? j.value("approval_id", "") : "";
}

// A connected client, an executor on it and the events it emits.
struct Rig {
  test::RosbridgeTestServer server;
  robot::ExecutionAuthority authority;
  std::unique_ptr<RosbridgeClient> client;
  std::unique_ptr<RosbridgeExecutor> executor;
  std::vector<ExecutionEvent> events;
  plan::Plan plan = pickAndPlace();
  robot::Approval approval;

  bool start(RosbridgeExecutorSettings settings = {}) {
    if (!server.listen()) return false;
    rosbridge::RosbridgeClientSettings cs;
    cs.initialBackoffMs = 50;
    client = std::make_unique<RosbridgeClient>(cs);
    executor = std::make_unique<RosbridgeExecutor>(*client, authority, settings);
    QObject::connect(executor.get(), &RosbridgeExecutor::progressed,
                     [this](const ExecutionEvent& e) { events.push_back(e); });
    client->connectTo(server.url());
    if (!QTest::qWaitFor([&] { return client->isConnected(); }, 5000)) return false;
    if (!QTest::qWaitFor([&] { return server.isSubscribed("/groundwork/status"); }, 5000))
      return false;
    auto a = robot::makeApproval(plan, std::string(64, 'a'), "scene.json", "tester");
    if (!a) return false;
    approval = *a;
    authority.grant(approval);
    return true;
  }
  bool waitTerminal(int ms = 5000) {
    return QTest::qWaitFor([&] { return !events.empty() && robot::isTerminal(events.back().kind); },
                           ms);
  }
  Kind last() const { return events.empty() ? Kind::Started : events.back().kind; }
  QString lastMessage() const {
    return events.empty() ? QString() : QString::fromStdString(events.back().message);
  }
  int robotMessages() const {
    return server.count("publish", "/groundwork/plan") +
           server.count("publish", "/groundwork/targets") + server.count("call_service");
  }
};

// The robot's statuses scripted one by one (no services, the test server does not run the plan):
// each is sent and waited for until the executor took it as an event or ignored it.
struct Driven {
  Rig rig;
  QStringList lines;
  bool start(int approvalPollMs = 100) {
    RosbridgeExecutorSettings settings;
    settings.useServices = false;
    settings.ackTimeoutMs = 20000;  // the statuses below come when the test sends them
    settings.approvalPollMs = approvalPollMs;
    if (!rig.start(settings)) return false;
    QObject::connect(rig.executor.get(), &RosbridgeExecutor::statusLine,
                     [this](const QString& l) { lines << l; });
    rig.executor->execute(rig.plan, rig.approval.id);
    return rig.last() == Kind::Started;
  }
  bool say(const std::string& step, const std::string& state, const std::string& message = "") {
    const std::size_t before = rig.events.size() + std::size_t(rig.executor->statusIgnored());
    rig.server.publishStatus(rig.approval.id, step, state, message);
    return QTest::qWaitFor([&] {
      return rig.events.size() + std::size_t(rig.executor->statusIgnored()) > before;
    }, 5000);
  }
  bool reported(const QString& text) const {
    for (const auto& l : lines)
      if (l.contains(text)) return true;
    return false;
  }
};

}  // namespace

class RosbridgeExecutorTest : public QObject {
  Q_OBJECT

 private slots:
  void approved_plan_runs_to_finished_with_the_approval_id_on_every_message() {
    Rig rig;
    QVERIFY(rig.start());
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::Finished);
    std::vector<Kind> kinds;
    for (const auto& e : rig.events) kinds.push_back(e.kind);
    std::vector<Kind> expected = {Kind::Started};
    for (int i = 0; i < 4; ++i) {
      expected.push_back(Kind::StepStarted);
      expected.push_back(Kind::StepDone);
    }
    expected.push_back(Kind::Finished);
    QCOMPARE(kinds, expected);
    QCOMPARE(rig.events[1].stepId, std::string("1"));
    QCOMPARE(rig.events[7].step, 3);

    const auto plans = rig.server.published("/groundwork/plan");
    QCOMPARE(int(plans.size()), 1);
    const auto planJson = nlohmann::json::parse(plans[0]["data"].get<std::string>());
    QCOMPARE(planJson["approval_id"].get<std::string>(), rig.approval.id);
    QCOMPARE(planJson["plan_sha256"].get<std::string>(), robot::planContentHash(rig.plan));
    QCOMPARE(planJson["task_steps"].size(), std::size_t(4));
    QCOMPARE(planJson["task_steps"][1]["action"].get<std::string>(),
             std::string("grasp('mug', force=5)"));
    // Each move_to carries its resolved target with its step id; other steps carry none.
    QCOMPARE(planJson["task_steps"][0]["step_id"].get<std::string>(), std::string("1"));
    QCOMPARE(planJson["task_steps"][0]["target"], nlohmann::json::array({0.40, 0.10, 0.20}));
    QCOMPARE(planJson["task_steps"][2]["target"], nlohmann::json::array({0.30, -0.20, 0.25}));
    QVERIFY(!planJson["task_steps"][1].contains("target"));

    const auto targets = rig.server.published("/groundwork/targets");
    QCOMPARE(int(targets.size()), 1);
    QCOMPARE(targets[0]["header"]["frame_id"].get<std::string>(), std::string("base"));
    QCOMPARE(targets[0]["poses"].size(), std::size_t(2));
    const auto& second = targets[0]["poses"][1];
    QCOMPARE(second["position"]["x"].get<double>(), 0.30);
    QCOMPARE(second["position"]["y"].get<double>(), -0.20);
    QCOMPARE(second["position"]["z"].get<double>(), 0.25);
    QCOMPARE(second["orientation"]["x"].get<double>(), 1.0);
    QCOMPARE(second["orientation"]["w"].get<double>(), 0.0);

    // Every std_msgs/String and every service call names the approval. The PoseArray is a
    // standard message with no field for it: it goes out right after the plan that does.
    int checked = 0;
    const auto& received = rig.server.received();
    for (std::size_t i = 0; i < received.size(); ++i) {
      const auto& f = received[i].frame;
      if (f["op"] == "publish" && f["topic"] != "/groundwork/targets") {
        QCOMPARE(payloadApproval(f["msg"]), rig.approval.id);
        ++checked;
      } else if (f["op"] == "publish") {
        QVERIFY(i > 0 && received[i - 1].frame["topic"] == "/groundwork/plan");
      } else if (f["op"] == "call_service") {
        QCOMPARE(f["args"]["approval_id"].get<std::string>(), rig.approval.id);
        ++checked;
      }
    }
    QCOMPARE(checked, 2);  // the plan and the start call
    QCOMPARE(rig.server.serviceCalls("/groundwork/start").size(), std::size_t(1));
    QCOMPARE(rig.executor->sentCount(), std::uint64_t(3));
    QCOMPARE(rig.executor->sent()[0].name, std::string("/groundwork/plan"));
    QCOMPARE(rig.executor->sent()[2].op, std::string("call_service"));
    QVERIFY(!rig.executor->isExecuting());
  }

  void nothing_is_sent_unless_the_plan_is_approved_data() {
    QTest::addColumn<QString>("change");
    QTest::addColumn<QString>("reason");
    QTest::newRow("never_approved") << "never_approved"
                                    << "nothing has been approved";
    QTest::newRow("approval_revoked") << "revoked"
                                      << "is stale: the scene changed";
    QTest::newRow("plan_hash_differs") << "edited"
                                       << "the plan changed after approval";
    QTest::newRow("another_approval_id") << "other_id"
                                         << "is not the one in force";
  }
  void nothing_is_sent_unless_the_plan_is_approved() {
    QFETCH(QString, change);
    QFETCH(QString, reason);
    Rig rig;
    QVERIFY(rig.start());
    plan::Plan plan = rig.plan;
    std::string id = rig.approval.id;
    robot::ExecutionAuthority fresh;
    std::unique_ptr<RosbridgeExecutor> unapproved;
    if (change == "never_approved") {
      unapproved = std::make_unique<RosbridgeExecutor>(*rig.client, fresh);
      QObject::connect(unapproved.get(), &RosbridgeExecutor::progressed,
                       [&](const ExecutionEvent& e) { rig.events.push_back(e); });
    } else if (change == "revoked") {
      rig.authority.revoke("the scene changed");
    } else if (change == "edited") {
      plan.steps[2].actionText = "move_to([0.30, -0.20, 0.05])";
      plan.steps[2].parse = plan::parseAction(plan.steps[2].actionText);
    } else {
      id = std::string(32, 'f');
    }
    RosbridgeExecutor& executor = unapproved ? *unapproved : *rig.executor;
    executor.execute(plan, id);
    QCOMPARE(int(rig.events.size()), 1);
    QCOMPARE(rig.last(), Kind::Refused);
    QVERIFY2(rig.lastMessage().contains(reason), qPrintable(rig.lastMessage()));
    QTest::qWait(200);
    QCOMPARE(rig.robotMessages(), 0);
    QCOMPARE(rig.server.count("publish"), 0);
    QCOMPARE(executor.sentCount(), std::uint64_t(0));
    QVERIFY(!executor.isExecuting());
  }

  void nothing_is_sent_while_disconnected() {
    Rig rig;
    QVERIFY(rig.start());
    rig.client->disconnectFromServer();
    rig.executor->execute(rig.plan, rig.approval.id);
    QCOMPARE(rig.last(), Kind::Refused);
    QVERIFY(rig.lastMessage().contains("not connected"));
    QCOMPARE(rig.robotMessages(), 0);
  }

  void lost_link_mid_plan_is_reported_and_never_resumed() {
    Rig rig;
    QVERIFY(rig.start());
    rig.server.setArm(test::ArmScript::DropAfterStep, 2);
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::LinkLost);
    QVERIFY2(rig.lastMessage().contains("was lost after step 2 was done"),
             qPrintable(rig.lastMessage()));
    QVERIFY(rig.lastMessage().contains(rig.server.url().toString()));
    QVERIFY(rig.lastMessage().contains("the arm's state is unknown"));
    QVERIFY(!rig.executor->isExecuting());

    QVERIFY(QTest::qWaitFor([&] { return rig.client->isConnected(); }, 5000));
    QVERIFY(QTest::qWaitFor([&] { return rig.server.isSubscribed("/groundwork/status"); }, 5000));
    const std::size_t events = rig.events.size();
    rig.server.publishStatus(rig.approval.id, "3", "running");
    QTest::qWait(300);
    QCOMPARE(rig.events.size(), events);  // a robot still talking about it changes nothing
    QVERIFY(rig.executor->statusIgnored() >= 1);
    QCOMPARE(rig.server.count("publish", "/groundwork/plan"), 1);
    QCOMPARE(rig.server.count("call_service", "/groundwork/start"), 1);
  }

  void robot_refusing_the_plan_ends_the_run() {
    Rig rig;
    QVERIFY(rig.start());
    rig.server.setArm(test::ArmScript::RefusePlan);
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::Refused);
    QVERIFY2(rig.lastMessage().contains("the robot refused approval " +
                                        QString::fromStdString(rig.approval.id)),
             qPrintable(rig.lastMessage()));
    QVERIFY(rig.lastMessage().contains("outside the workspace"));
  }

  void slow_acknowledgement_stops_the_run_and_publishes_a_stop() {
    Rig rig;
    RosbridgeExecutorSettings settings;
    settings.ackTimeoutMs = 200;
    QVERIFY(rig.start(settings));
    rig.server.setArm(test::ArmScript::SlowAck);
    rig.server.slowAckMs = 2000;
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::Stopped);
    QVERIFY2(rig.lastMessage().contains("no acknowledgement from the robot"),
             qPrintable(rig.lastMessage()));
    QTRY_COMPARE(rig.server.count("publish", "/groundwork/stop"), 1);
    const auto stop = rig.server.published("/groundwork/stop")[0];
    QCOMPARE(payloadApproval(stop), rig.approval.id);
    QVERIFY(stop["data"].get<std::string>().find("\"command\":\"stop\"") != std::string::npos);
    QTRY_COMPARE(rig.server.count("call_service", "/groundwork/stop_execution"), 1);
  }

  void robot_that_does_not_start_is_not_run_data() {
    QTest::addColumn<int>("script");
    QTest::addColumn<QString>("reason");
    QTest::newRow("no_services") << int(test::ArmScript::NoServices) << "does not exist";
    QTest::newRow("start_call_times_out")
        << int(test::ArmScript::IgnoreCalls) << "no answer from service /groundwork/start";
  }
  void robot_that_does_not_start_is_not_run() {
    QFETCH(int, script);
    QFETCH(QString, reason);
    Rig rig;
    RosbridgeExecutorSettings settings;
    settings.serviceTimeoutMs = 200;
    QVERIFY(rig.start(settings));
    rig.server.setArm(test::ArmScript(script));
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::Stopped);
    QVERIFY2(rig.lastMessage().contains("did not start"), qPrintable(rig.lastMessage()));
    QVERIFY2(rig.lastMessage().contains(reason), qPrintable(rig.lastMessage()));
    for (const auto& e : rig.events) QVERIFY(e.kind != Kind::Started);
    QTRY_COMPARE(rig.server.count("publish", "/groundwork/stop"), 1);
  }

  void without_services_the_robot_runs_the_plan_it_receives() {
    Rig rig;
    RosbridgeExecutorSettings settings;
    settings.useServices = false;
    QVERIFY(rig.start(settings));
    rig.server.setArm(test::ArmScript::NoServices);
    rig.server.setStartOnPlan(true);
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::Finished);
    QCOMPARE(rig.server.count("call_service"), 0);
  }

  void stop_publishes_a_stop_at_once_data() {
    QTest::addColumn<bool>("running");
    QTest::newRow("while_running") << true;
    QTest::newRow("while_idle") << false;
  }
  void stop_publishes_a_stop_at_once() {
    QFETCH(bool, running);
    Rig rig;
    QVERIFY(rig.start());
    rig.server.stepMs = 300;
    if (running) {
      rig.executor->execute(rig.plan, rig.approval.id);
      QVERIFY(QTest::qWaitFor([&] { return rig.last() == Kind::StepStarted; }, 5000));
    }
    const std::uint64_t before = rig.executor->sentCount();
    rig.executor->stop();
    // Sent before stop() returns, not on a later turn of the event loop.
    QCOMPARE(rig.executor->sentCount(), before + 2);
    QCOMPARE(rig.executor->sent()[rig.executor->sent().size() - 2].name,
             std::string("/groundwork/stop"));
    QCOMPARE(rig.executor->sent().back().name, std::string("/groundwork/stop_execution"));
    QTRY_COMPARE(rig.server.count("publish", "/groundwork/stop"), 1);
    QCOMPARE(payloadApproval(rig.server.published("/groundwork/stop")[0]), rig.approval.id);
    QTRY_COMPARE(rig.server.stopsReceived(), 2);  // the topic and the service
    QCOMPARE(rig.last() == Kind::Stopped, running);
    QVERIFY(!rig.executor->isExecuting());
    const std::size_t events = rig.events.size();
    QTest::qWait(400);
    QCOMPARE(rig.events.size(), events);
  }

  void approval_going_stale_mid_run_sends_a_stop() {
    Rig rig;
    QVERIFY(rig.start());
    rig.server.stepMs = 100;
    QObject::connect(rig.executor.get(), &RosbridgeExecutor::progressed, [&](const ExecutionEvent& e) {
      if (e.kind == Kind::StepDone && e.step == 0) rig.authority.revoke("a marker was moved");
    });
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::Stopped);
    QVERIFY2(
        rig.lastMessage().contains("stale") && rig.lastMessage().contains("a marker was moved"),
        qPrintable(rig.lastMessage()));
    QTRY_COMPARE(rig.server.count("publish", "/groundwork/stop"), 1);
    for (const auto& e : rig.events) QVERIFY(!(e.kind == Kind::StepStarted && e.step > 1));
  }

  void status_for_another_approval_is_ignored() {
    Rig rig;
    QVERIFY(rig.start());
    rig.server.stepMs = 60;
    QSignalSpy lines(rig.executor.get(), &RosbridgeExecutor::statusLine);
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(QTest::qWaitFor([&] { return rig.last() == Kind::StepStarted; }, 5000));
    rig.server.publishStatus(std::string(32, 'e'), "1", "failed", "not ours");
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::Finished);
    QCOMPARE(rig.executor->statusIgnored(), 1);
    bool reported = false;
    for (const auto& l : lines)
      reported = reported || l[0].toString().contains("ignored a status for approval eeee");
    QVERIFY(reported);
  }

  // execute --from-step 3: only steps 3.. are sent, with their own ids, from_step, the prefix's
  // ids and hash; the robot's reports follow the plan's indexes; a report of a step that ran
  // before (or one skipped) is ignored; the gate is first asked before step 3.
  void a_run_from_a_later_step_sends_and_follows_only_the_rest() {
    Rig rig;
    RosbridgeExecutorSettings settings;
    QVERIFY(rig.start(settings));
    std::vector<int> gated;
    rig.executor->setStepGate([&](int next) {
      gated.push_back(next);
      return std::string();
    });
    RunStart from;
    from.firstStep = 2;
    rig.executor->execute(rig.plan, rig.approval.id, from);
    QVERIFY(rig.waitTerminal());
    QCOMPARE(rig.last(), Kind::Finished);
    std::vector<std::string> started;
    for (const auto& e : rig.events)
      if (e.kind == Kind::StepStarted) started.push_back(e.stepId + "@" + std::to_string(e.step));
    QCOMPARE(started, (std::vector<std::string>{"3@2", "4@3"}));
    QCOMPARE(gated, (std::vector<int>{2, 3}));
    QVERIFY(rig.events.front().message.find("from step 3") != std::string::npos);
    const auto plans = rig.server.published("/groundwork/plan");
    QCOMPARE(int(plans.size()), 1);
    const auto m = nlohmann::json::parse(plans[0]["data"].get<std::string>());
    QCOMPARE(m["approval_id"].get<std::string>(), rig.approval.id);
    QCOMPARE(m["plan_sha256"].get<std::string>(), robot::planContentHash(rig.plan));
    QCOMPARE(m["from_step"].get<int>(), 3);
    QCOMPARE(m["steps_total"].get<int>(), 4);
    QCOMPARE(m["prefix_steps"].size(), std::size_t(2));
    QCOMPARE(m["prefix_steps"][1]["step_id"].get<std::string>(), std::string("2"));
    QCOMPARE(m["prefix_steps"][1]["action"].get<std::string>(), std::string("grasp('mug', force=5)"));
    plan::Plan prefix;
    prefix.steps = {rig.plan.steps[0], rig.plan.steps[1]};
    QCOMPARE(m["prefix_sha256"].get<std::string>(), robot::planContentHash(prefix));
    QCOMPARE(m["task_steps"].size(), std::size_t(2));
    QCOMPARE(m["task_steps"][0]["step_id"].get<std::string>(), std::string("3"));
    QCOMPARE(m["task_steps"][0]["target"], nlohmann::json::array({0.30, -0.20, 0.25}));
    const auto targets = rig.server.published("/groundwork/targets");
    QCOMPARE(targets[0]["poses"].size(), std::size_t(1));  // step 1's move ran before
    // A whole run says from_step 1 and nothing about a prefix.
    const auto whole = nlohmann::json::parse(planMessage(rig.plan, "x")["data"].get<std::string>());
    QCOMPARE(whole["from_step"].get<int>(), 1);
    QVERIFY(!whole.contains("prefix_sha256") && !whole.contains("prefix_steps"));
  }

  void a_run_from_a_later_step_ignores_reports_of_the_steps_before() {
    Driven d;
    RosbridgeExecutorSettings settings;
    settings.useServices = false;
    settings.ackTimeoutMs = 20000;
    QVERIFY(d.rig.start(settings));
    QObject::connect(d.rig.executor.get(), &RosbridgeExecutor::statusLine, [&d](const QString& l) { d.lines << l; });
    RunStart from;
    from.firstStep = 2;
    d.rig.executor->execute(d.rig.plan, d.rig.approval.id, from);
    QCOMPARE(d.rig.last(), Kind::Started);
    QVERIFY(d.say("1", "running"));  // ran in the run before: not this run's
    QVERIFY(d.say("2", "done"));
    QVERIFY(d.say("4", "running"));  // skips step 3
    QCOMPARE(d.rig.executor->statusIgnored(), 3);
    QCOMPARE(d.rig.executor->currentStep(), -1);
    QVERIFY(d.say("3", "running"));
    QCOMPARE(d.rig.last(), Kind::StepStarted);
    QCOMPARE(d.rig.events.back().step, 2);
    QVERIFY(d.say("3", "done"));
    QVERIFY(d.say("", "finished"));  // step 4 has not run
    QCOMPARE(d.rig.executor->statusIgnored(), 4);
    QVERIFY(d.say("4", "running"));
    QVERIFY(d.say("4", "done"));
    QVERIFY(d.say("", "finished"));
    QCOMPARE(d.rig.last(), Kind::Finished);
  }

  void a_start_outside_the_plan_sends_nothing() {
    Rig rig;
    QVERIFY(rig.start());
    for (int first : {-1, 4, 9}) {
      RunStart from;
      from.firstStep = first;
      rig.executor->execute(rig.plan, rig.approval.id, from);
      QCOMPARE(rig.last(), Kind::Refused);
      QVERIFY2(rig.lastMessage().contains("cannot start at step"), qPrintable(rig.lastMessage()));
    }
    QTest::qWait(50);
    QCOMPARE(rig.robotMessages(), 0);
    QVERIFY(!rig.executor->isExecuting());
  }

  void finished_while_the_last_step_runs_is_ignored() {
    Driven d;
    QVERIFY(d.start());
    for (const char* s : {"1", "2", "3"}) {
      QVERIFY(d.say(s, "running"));
      QVERIFY(d.say(s, "done"));
    }
    QVERIFY(d.say("4", "running"));
    QCOMPARE(d.rig.last(), Kind::StepStarted);
    QVERIFY(d.say("", "finished"));  // step 4 is still under way
    QCOMPARE(d.rig.executor->statusIgnored(), 1);
    QVERIFY(d.rig.executor->isExecuting());
    QCOMPARE(d.rig.last(), Kind::StepStarted);
    QVERIFY2(d.reported("ignored an out-of-order status: finished while step 4 runs"),
             qPrintable(d.lines.join('\n')));
    QVERIFY(d.say("4", "done"));
    QVERIFY(d.say("", "finished"));
    QCOMPARE(d.rig.last(), Kind::Finished);
    QVERIFY(!d.rig.executor->isExecuting());
    QCOMPARE(d.rig.executor->statusIgnored(), 1);
  }

  void finished_before_any_step_or_after_a_middle_step_is_ignored() {
    Driven d;
    QVERIFY(d.start());
    QVERIFY(d.say("", "finished"));
    QVERIFY2(d.reported("ignored an out-of-order status: finished while no step has started"),
             qPrintable(d.lines.join('\n')));
    QVERIFY(d.say("1", "running"));
    QVERIFY(d.say("1", "done"));
    QVERIFY(d.say("", "finished"));
    QVERIFY(d.reported("ignored an out-of-order status: finished while step 1 is done"));
    QCOMPARE(d.rig.executor->statusIgnored(), 2);
    QVERIFY(d.rig.executor->isExecuting());
    d.rig.executor->stop();
  }

  void robot_failing_a_step_of_our_approval_ends_the_run_with_its_reason() {
    Driven d;
    QVERIFY(d.start());
    QVERIFY(d.say("1", "running"));
    QVERIFY(d.say("1", "done"));
    QVERIFY(d.say("2", "running"));
    QVERIFY(d.say("2", "failed", "gripper jammed"));
    QCOMPARE(d.rig.last(), Kind::StepFailed);
    QCOMPARE(d.rig.events.back().step, 1);
    QCOMPARE(d.rig.events.back().stepId, std::string("2"));
    QCOMPARE(d.rig.lastMessage(), QString("step 2 failed on the robot: gripper jammed"));
    QVERIFY(!d.rig.executor->isExecuting());
    QCOMPARE(d.rig.executor->statusIgnored(), 0);
    // A failure without a step names the step under way.
    Driven e;
    QVERIFY(e.start());
    QVERIFY(e.say("1", "running"));
    QVERIFY(e.say("", "failed"));
    QCOMPARE(e.rig.last(), Kind::StepFailed);
    QCOMPARE(e.rig.lastMessage(), QString("step 1 failed on the robot"));
  }

  void a_failure_reported_for_another_step_is_ignored() {
    Driven d;
    QVERIFY(d.start());
    QVERIFY(d.say("1", "running"));
    QVERIFY(d.say("3", "failed", "not this one"));
    QCOMPARE(d.rig.executor->statusIgnored(), 1);
    QVERIFY(d.reported("ignored an out-of-order status: step 3 failed while step 1 runs"));
    QVERIFY(d.rig.executor->isExecuting());
    d.rig.executor->stop();
  }

  void statuses_with_an_unknown_state_or_step_are_ignored_with_their_reason() {
    Driven d;
    QVERIFY(d.start());
    QVERIFY(d.say("1", "running"));
    QVERIFY(d.say("1", "paused"));
    QVERIFY2(d.reported("ignored a status with the unknown state \"paused\""), qPrintable(d.lines.join('\n')));
    QVERIFY(d.say("9", "done"));
    QVERIFY(d.reported("ignored a status for step 9, which the plan does not have"));
    QVERIFY(d.say("", "running"));
    QVERIFY(d.reported("ignored a \"running\" status without a step_id"));
    QVERIFY(d.say("3", "running"));  // a step that is not next
    QVERIFY(d.reported("ignored an out-of-order status: step 3 running while step 1 runs"));
    QVERIFY(d.say("1", "done"));
    QVERIFY(d.say("1", "done"));  // the same step reported done twice
    QVERIFY(d.reported("ignored an out-of-order status: step 1 done while step 1 is done"));
    QCOMPARE(d.rig.executor->statusIgnored(), 5);
    QVERIFY(d.rig.executor->isExecuting());
    // None of them was taken as progress: step 1 started and was done, nothing more.
    int started = 0, done = 0;
    for (const auto& e : d.rig.events) {
      started += e.kind == Kind::StepStarted;
      done += e.kind == Kind::StepDone;
    }
    QCOMPARE(started, 1);
    QCOMPARE(done, 1);
    d.rig.executor->stop();
  }

  // Revoked between two statuses, long before the next poll of the authority: the next status
  // is not taken as progress; the run stops there with a stop sent.
  void a_status_after_the_approval_went_stale_stops_the_run() {
    Driven d;
    QVERIFY(d.start(60000));
    QVERIFY(d.say("1", "running"));
    QVERIFY(d.say("1", "done"));
    d.rig.authority.revoke("the plan was edited");
    QVERIFY(d.say("2", "running"));
    QCOMPARE(d.rig.last(), Kind::Stopped);
    QVERIFY2(d.rig.lastMessage().contains("approval went stale while the robot ran it") &&
                 d.rig.lastMessage().contains("the plan was edited"),
             qPrintable(d.rig.lastMessage()));
    for (const auto& e : d.rig.events) QVERIFY(!(e.kind == Kind::StepStarted && e.step > 0));
    QTRY_COMPARE(d.rig.server.count("publish", "/groundwork/stop"), 1);
  }

  void a_second_plan_is_refused_while_one_runs() {
    Rig rig;
    QVERIFY(rig.start());
    rig.server.stepMs = 200;
    rig.executor->execute(rig.plan, rig.approval.id);
    QVERIFY(rig.executor->isExecuting());
    rig.executor->execute(rig.plan, rig.approval.id);
    QCOMPARE(rig.last(), Kind::Refused);
    QVERIFY(rig.lastMessage().contains("still running"));
    QVERIFY(rig.executor->isExecuting());
    QTRY_COMPARE(rig.server.count("call_service", "/groundwork/start"), 1);
    QTest::qWait(100);
    QCOMPARE(rig.server.count("publish", "/groundwork/plan"), 1);
    rig.executor->stop();
  }
};

GW_TEST_GUILESS_MAIN(RosbridgeExecutorTest)

}  // namespace rosbridge_executor_test

#include "rosbridge_executor_test.moc"
