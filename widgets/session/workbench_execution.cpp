// The Workbench's plan on its way to the arm: the robot target from the settings, Send (under
// the approval unit, recorded in the outbox), Stop, the execution's events as statuses, the
// operator's decisions to the archive, and the selected step with what it leads back to.
#include "session/workbench.h"
#include "core/qstring.h"

#include "archive/archive.h"
#include "document/outbox.h"

#include <QFileInfo>

namespace gw::ui {

void Workbench::applyRobotTarget() {
  document::RobotTarget target;
  target.kind = settings_.robotTarget == "rosbridge" ? document::RobotTarget::Kind::Rosbridge : document::RobotTarget::Kind::Simulated;
  target.url = settings_.rosbridgeUrl;
  target.topics.plan = settings_.rosPlanTopic;
  target.topics.status = settings_.rosStatusTopic;
  target.topics.stop = settings_.rosStopTopic;
  target.topics.targets = settings_.rosTargetsTopic;
  target.topics.startService = settings_.rosStartService;
  target.topics.stopService = settings_.rosStopService;
  if (auto st = execution_.setTarget(target); !st) setStatus(document::Component::Robot, document::Health::Error, qs(st.error()));
}

void Workbench::onExecutionEvent(const robot::ExecutionEvent& e) {
  using K = robot::ExecutionEvent::Kind;
  const QString text = qs(e.message);
  switch (e.kind) {
    case K::Started:
    case K::StepStarted:
    case K::StepDone: setStatus(document::Component::Robot, document::Health::Ok, text); break;
    case K::Finished: setStatus(document::Component::Robot, document::Health::Ok, tr("done: %1").arg(text)); break;
    case K::Stopped:
    case K::Refused: setStatus(document::Component::Robot, document::Health::Warn, text); break;
    case K::StepFailed:
    case K::LinkLost: setStatus(document::Component::Robot, document::Health::Error, text); break;
  }
  if (robot::isTerminal(e.kind)) say(text);
  recordRunEvent(e);
}

Status Workbench::send() {
  const document::PlanDraft& d = draft();
  if (running() || !scene_ || !d.canSend()) {
    return refuse(running() ? tr("the loop is still running")
                  : !scene_ ? tr("no scene to send a plan for")
                            : tr("not sent: %1").arg(qs(d.sendBlocker())));
  }
  // A re-plan goes on from step K+1 once the operator confirmed it at this revision, with its
  // executed prefix intact: the approval binds the prefix's state (settings), as
  // `approve --from-step K+1` does, and the arm it ran on resumes where step K left it.
  if (replan_) {
    if (replan_->review.sent())
      return refuse(tr("not sent: this re-plan went out already; re-plan again from where the run stopped"));
    if (const std::string p = replan_->review.prefixProblem(d); !p.empty())
      return refuse(tr("not sent: refused: %1").arg(qs(p)));
    if (!replan_->review.confirmedAt(d.revision()))
      return refuse(tr("not sent: confirm the re-plan first (approve its changed and added steps, then Confirm re-plan)"));
    // The stopped run the review is of is still lastRun_ (a new input resets both; a Send replaces
    // it only after this check).
    if (replan_->review.executed() > 0) {
      if (!lastRun_) return refuse(tr("not sent: the run this re-plan goes on from is gone"));
      if (const QString why = resumeTargetProblem(lastRun_->target); !why.isEmpty()) return refuse(tr("not sent: %1").arg(why));
    }
  }
  // The approval unit decides, as for `approve` and `execute` (document::ExecutionController::send).
  document::SendOptions options;
  options.settings = replan_ ? replan_->settings : settings_.verifierSettings();
  if (replan_) options.resume = replan_->resume;
  options.task = task_.toStdString();
  options.cloudSha256 = scene_->cloudSha256();
  options.allowUnsigned = settings_.allowUnsignedApprovals;
  const nlohmann::json planJson = d.toJson();
  auto approval = execution_.send(d, scene_->planScene(), scene_->sceneJson().dump(), settings_.operatorOrLogin(), options);
  if (!approval) {
    setStatus(document::Component::Robot, document::Health::Warn, qs(approval.error()));
    return refuse(qs(approval.error()));
  }
  // The approvals went out with this send: whatever becomes of the run, they never enable Send
  // again (the run goes on: the draft's revision is unchanged).
  lastRun_ = RunRecord{planJson, scene_, replan_ ? replan_->review.executed() : 0, false, false,
                       execution_.targetDescription()};
  watchedView_.reset();  // a view from before this run is no newer view of its cell
  if (replan_) replan_->review.markSent();
  editing_.draft().markSent();
  editing_.undoStack().setClean();  // the edits went out: a new input need not ask about them
  recordDecision("approve", "send: approval " + approval->id + " to " + execution_.targetDescription().toStdString() +
                                (approval->signature.empty() ? " (unsigned)" : " (signed)"),
                 planJson, {{"plan", planJson}, {"approval", robot::toJson(*approval)}});
  QString folder = qs(settings_.outboxFolder);
  if (folder.isEmpty())  // beside the archive: ~/.local/share/groundwork/outbox
    folder = QFileInfo(qs(archive::defaultArchivePath())).absolutePath() + QStringLiteral("/outbox");
  nlohmann::json doc = {{"task", task_.toStdString()},
                        {"scene", input_ && !input_->paths.empty() ? input_->paths.front() : std::string()},
                        {"frame", frameIndex_},
                        {"target", execution_.targetDescription().toStdString()},
                        {"approval", robot::toJson(*approval)},
                        {"plan", planJson},
                        {"verification", plan::toJson(d.verification())},
                        {"approved_revision", d.revision()}};
  const auto written = document::Outbox(folder.toStdString()).record(doc);
  if (!written) say(tr("sent, but the record was not written: %1").arg(qs(written.error())));
  lastSent_ = written ? qs(*written) : QString();
  emit planFacet_.planSent(lastSent_);
  emit planFacet_.replanChanged();
  return {};
}

void Workbench::stop() {
  const auto inForce = execution_.authority().current();
  execution_.stop(tr("the operator pressed Stop"));
  cancel();
  const nlohmann::json planJson = draft().empty() ? nlohmann::json() : draft().toJson();
  editing_.draft().revokeApprovals();
  recordDecision("reject", std::string("stop: the operator pressed Stop") +
                               (inForce ? "; approval " + inForce->id + " revoked" : std::string("; approvals revoked")),
                 planJson, planJson);
  setStatus(document::Component::Robot, document::Health::Warn, tr("stopped by the operator: approvals revoked"));
}

void Workbench::recordDecision(const std::string& decision, const std::string& note, const nlohmann::json& before,
                               const nlohmann::json& after) {
  if (settings_.archivePath.empty()) return;  // no archive set
  auto store = archive::Archive::open(settings_.archivePath);
  if (!store) return say(tr("the decision was not archived: %1").arg(qs(store.error())));
  if (archiveSession_ < 0) {
    archive::SessionInfo info;
    info.task = task_.toStdString();
    info.sceneRef = input_ && !input_->paths.empty() ? input_->paths.front() : std::string();
    info.scene = scene_ ? scene_->sceneJson() : nlohmann::json();
    info.settings = {{"client", "groundwork gui"}, {"operator", settings_.operatorOrLogin()}};
    auto session = (*store)->beginSession(info);
    if (!session) return say(tr("the decision was not archived: %1").arg(qs(session.error())));
    archiveSession_ = *session;
  }
  archive::OperatorDecision d;
  const document::PlanDraft& plan = draft();
  for (std::size_t i = 0; i < plan.size() && !d.iteration; ++i)
    if (plan.step(i).sourceIteration >= 0) d.iteration = plan.step(i).sourceIteration;
  d.decision = decision;
  d.before = before;
  d.after = after;
  d.note = note + " (by " + settings_.operatorOrLogin() + ")";
  if (auto st = (*store)->addOperatorDecision(archiveSession_, d); !st)
    say(tr("the decision was not archived: %1").arg(qs(st.error())));
}

void Workbench::selectStep(int row) {
  if (row >= static_cast<int>(draft().size())) row = -1;
  selectedStep_ = row;
  emit planFacet_.stepSelected(row);
}

StepTrace Workbench::trace(int row) const {
  StepTrace t;
  const document::PlanDraft& d = draft();
  if (row < 0 || row >= static_cast<int>(d.size())) return t;
  t.row = row;
  const document::DraftStep& s = d.step(static_cast<std::size_t>(row));
  t.iteration = s.sourceIteration;
  const auto& reports = d.verification().steps;
  if (static_cast<std::size_t>(row) < reports.size()) {
    t.target = reports[static_cast<std::size_t>(row)].effector;
    t.closedAfter = !reports[static_cast<std::size_t>(row)].held.empty();
  }
  if (scene_) {
    const std::string object = s.parse.ok() ? s.parse.action->object : std::string();
    std::optional<Eigen::Vector3d> target = s.parse.ok() ? s.parse.action->position : std::nullopt;
    if (!target) target = t.target;
    t.objectIndex = scene_->objectForStep(object, target);
  }
  return t;
}

}  // namespace gw::ui
