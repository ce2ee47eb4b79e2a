// Session files of the workbench: save and reopen a sitting (input, frame, task, marker
// corrections, plan draft, recorded dialogue).
#include "session/workbench.h"
#include "core/qstring.h"
#include "core/json_limits.h"

#include "archive/archive.h"
#include "calibration/rebased_source.h"
#include "core/files.h"
#include "core/json_geometry.h"
#include "document/session_file.h"
#include "core/json_limits.h"

#include <QDateTime>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>

#include <algorithm>
#include <cmath>

namespace gw::ui {
Status Workbench::saveSession(const QString& path) {
  if (!input_) return makeError("nothing is open: there is no session to save");
  const QString file = QFileInfo(path).absoluteFilePath();
  if (auto st = writeFile(file.toStdString(), sessionDocument().dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
      !st)
    return st;
  setSessionFile(file);
  say(tr("Session saved to %1").arg(file));
  return {};
}

nlohmann::json Workbench::sessionDocument() const {
  nlohmann::json corrections = nlohmann::json::array();
  if (scene_)
    for (const auto& [object, px] : scene_->corrections())
      if (object < scene_->markers().size())
        corrections.push_back({{"object", object}, {"name", scene_->markers()[object].object.name}, {"px", {px.x, px.y}}});
  nlohmann::json objectNames = nlohmann::json::array();  // as the operator named them
  if (scene_)
    for (const auto& m : scene_->markers()) objectNames.push_back({{"name", m.object.name}, {"fragile", m.object.fragile}});
  nlohmann::json doc = {{"groundwork_session", document::kSessionVersion},
                        {"inputs", input_->paths},
                        {"frame", frameIndex_},
                        {"task", task_.toStdString()},
                        {"marker_corrections", corrections},
                        {"object_names", objectNames},
                        {"plan", draft().empty() ? nlohmann::json() : draft().toJson()},
                        {"dialogue", outcome_ ? loop::sessionJson(*outcome_) : nlohmann::json()}};
  // A calibration applied in the workbench (the Calibrate dialog): every frame's camera_to_base
  // moved by one correction, which a reopened session puts back on its input.
  if (const auto* rebased = dynamic_cast<const calibration::RebasedSource*>(input_->source.get()))
    doc["calibration"] = {{"correction", gw::toJson(rebased->correction())},
                          {"label", rebased->label()},
                          {"camera_to_base", scene_ ? gw::toJson(scene_->frame().cameraToBase) : nlohmann::json()}};
  return doc;
}

QString Workbench::defaultRecoveryPath() {
  return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + QStringLiteral("/recovery/session.json");
}

void Workbench::enableRecovery(const QString& path) {
  recoveryPath_ = path;
  recoveryTimer_.start();
}

void Workbench::scheduleRecovery() {
  if (recoveryPath_.isEmpty()) return;
  recoveryDirty_ = true;
  if (!recoveryDebounce_.isActive()) recoveryDebounce_.start();
}

Status Workbench::writeRecovery() {
  if (recoveryPath_.isEmpty() || !input_ || pendingSession_) return {};
  nlohmann::json doc = sessionDocument();
  // The approval states as they were, for the record: a recovered plan is never approved (the
  // operator approves it again).
  nlohmann::json states = nlohmann::json::array();
  for (std::size_t i = 0; i < draft().size(); ++i) states.push_back(document::stepStateName(draft().state(i)));
  doc["recovery"] = {{"approval_states", states}, {"saved_at", QDateTime::currentDateTimeUtc().toString(Qt::ISODate).toStdString()}};
  if (nlohmann::json run = stoppedRunJson(); !run.is_null()) doc["recovery"]["stopped_run"] = std::move(run);
  recoveryDirty_ = false;
  if (auto st = ensureDirectory(QFileInfo(recoveryPath_).absolutePath().toStdString()); !st) return st;
  return writeFile(recoveryPath_.toStdString(), doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

Status Workbench::restoreRecovery(const QString& path) {
  auto st = openSession(path);
  if (st) setSessionFile(QString());  // a crash's file is no session of the operator's
  return st;
}

void Workbench::discardRecovery() {
  if (!recoveryPath_.isEmpty()) QFile::remove(recoveryPath_);
}

Status Workbench::openSession(const QString& path) {
  auto session = document::readSessionFile(path.toStdString());
  if (!session) return Error{session.error()};
  if (auto st = openSessionDocument(std::move(session).value(), path.toStdString()); !st) return st;
  if (path != recoveryPath_) setSessionFile(QFileInfo(path).absoluteFilePath());
  return {};
}

Status Workbench::openSessionDocument(document::SessionFile session, const std::string& origin) {
  QStringList paths;
  for (const auto& p : session.inputs) paths << qs(p);
  pendingCalibration_.reset();
  if (session.calibration) pendingCalibration_.emplace(session.calibration->correction, session.calibration->label);
  pendingSession_ = std::move(session);
  if (auto st = open(paths, {}); !st) {
    pendingSession_.reset();
    pendingCalibration_.reset();
    return makeError(origin + ": " + st.error());
  }
  return {};
}

QString Workbench::archivePath() const {
  return qs(settings_.archivePath.empty() ? archive::defaultArchivePath() : settings_.archivePath);
}

Result<std::vector<std::pair<std::int64_t, QString>>> Workbench::archivedSessions() const {
  auto store = archive::Archive::open(archivePath().toStdString());
  if (!store) return Error{store.error()};
  auto rows = (*store)->sessions();
  if (!rows) return Error{rows.error()};
  std::vector<std::pair<std::int64_t, QString>> out;
  for (const auto& r : *rows)
    out.emplace_back(r.id, QStringLiteral("%1  %2  %3  (%4)")
                               .arg(r.id)
                               .arg(qs(r.createdAt), qs(r.task), qs(r.outcome.empty() ? "unfinished" : r.outcome)));
  std::reverse(out.begin(), out.end());
  return out;
}

// The archive's rows in the shape of a session file, so that one path replays both.
Status Workbench::openArchivedSession(std::int64_t id) {
  auto store = archive::Archive::open(archivePath().toStdString());
  if (!store) return Error{store.error()};
  auto session = (*store)->session(id);
  if (!session) return Error{session.error()};
  auto rows = (*store)->iterations(id);
  if (!rows) return Error{rows.error()};
  nlohmann::json iterations = nlohmann::json::array();
  for (const auto& r : *rows)
    iterations.push_back({{"index", r.index},
                          {"kind", r.kind},
                          {"prompt", r.prompt},
                          {"system_prompt", r.systemPrompt},
                          {"vlm", {{"backend", r.backend}, {"model", r.model}, {"raw", r.rawReply}, {"parsed", r.plan},
                                   {"latency_ms", r.latencyMs}, {"error", r.error},
                                   {"usage", {{"prompt_tokens", r.promptTokens}, {"completion_tokens", r.completionTokens}}}}},
                          {"findings", r.findings},
                          {"supervisor", r.supervisor}});
  const nlohmann::json doc = {
      {"groundwork_session", document::kSessionVersion},
      {"inputs", nlohmann::json::array({session->sceneRef})},
      {"task", session->task},
      {"plan", session->finalPlan},
      {"dialogue", {{"iterations", iterations}, {"outcome", session->outcome}, {"reason", session->outcomeReason}}}};
  const std::string origin = archivePath().toStdString() + ", session " + std::to_string(id);
  if (session->sceneRef.empty() || !QFileInfo::exists(qs(session->sceneRef)))
    return makeError(origin + ": its input " + (session->sceneRef.empty() ? "is not recorded" : session->sceneRef + " is gone"));
  auto read = document::sessionFromJson(doc, origin);
  if (!read) return Error{read.error()};
  return openSessionDocument(std::move(read).value(), origin);
}

void Workbench::applyPendingSession() {
  document::SessionFile doc = std::move(*pendingSession_);
  pendingSession_.reset();
  if (doc.frame && *doc.frame != frameIndex_ && *doc.frame < frameCount()) {
    pendingSession_ = std::move(doc);  // perceive the session's own frame first
    startPerception(*pendingSession_->frame);
    return;
  }
  for (const auto& w : doc.warnings) say(qs(w));
  if (doc.task) task_ = qs(*doc.task);
  if (scene_) {
    auto next = std::make_shared<document::SceneState>(*scene_);
    for (const auto& c : doc.corrections) {
      if (c.object < next->markers().size() && next->markers()[c.object].hasMarker() && !movedFrom_.count(c.object))
        movedFrom_[c.object] = next->markers()[c.object].marker().base;
      if (auto st = next->moveMarker(c.object, c.px); !st) say(qs(st.error()));
    }
    for (const auto& n : doc.objectNames) {
      if (n.object >= next->markers().size()) continue;
      const segmentation::ObjectInfo& now = next->markers()[n.object].object;
      if (now.name == n.name && now.fragile == n.fragile) continue;
      if (auto st = next->renameObject(n.object, n.name, n.fragile); !st) say(qs(st.error()));
    }
    scene_ = next;
  }
  if (!doc.dialogue.is_null()) {
    const auto format = document::parseImageFormat(settings_.imageFormat);
    if (auto images = scene_ ? scene_->promptImages(format ? *format : document::ImageFormat::Png)
                             : Result<std::vector<models::ChatImage>>(makeError("no scene")))
      dialogue_.setImages(*images);
    if (auto st = dialogue_.applySessionJson(doc.dialogue); !st) say(qs(st.error()));
    emit loopFacet_.dialogueChanged(-1);
  }
  if (doc.plan) editing_.loadPlan(*doc.plan, -1);
  editing_.draft().markersChanged(makeVerifier());
  emit sceneFacet_.sceneChanged(false);  // the session's marker moves and names
  recomputeSupervisorStatus();
  say(tr("Session restored: %1").arg(qs(doc.task.value_or(std::string()))));
  if (doc.stoppedRun) restoreStoppedRun(*doc.stoppedRun);
}

// {"plan": the plan as sent, "steps_done": K, "target": the arm, "ended": whether the run had
// ended (a crash during a run leaves the arm stopped by the link's loss, SECURITY.md, after K
// steps or inside step K+1), "replan_under_review": whether a re-plan waited for the operator}.
nlohmann::json Workbench::stoppedRunJson() const {
  if (!lastRun_ || lastRun_->finished || lastRun_->done == 0) return nullptr;
  const std::size_t steps = lastRun_->plan.value("task_steps", nlohmann::json::array()).size();
  if (lastRun_->done >= steps) return nullptr;
  return {{"plan", lastRun_->plan},
          {"steps_done", lastRun_->done},
          {"target", lastRun_->target.toStdString()},
          {"ended", lastRun_->ended},
          {"replan_under_review", replan_ && !replan_->review.sent()}};
}

// Checked as it was read (document/session_file.h); here it becomes the last run again.
void Workbench::restoreStoppedRun(const document::StoppedRun& r) {
  if (!scene_) return say(tr("the recovery file's stopped run is not restored: no scene was restored"));
  lastRun_ = RunRecord{r.plan, scene_, r.stepsDone, true, false, qs(r.target), true};
  QString text = tr("Before Groundwork ended, steps 1..%1 of the last run ran on %2").arg(r.stepsDone).arg(lastRun_->target);
  if (!r.ended) text += tr(" (it was still running: the arm may have begun step %1)").arg(r.stepsDone + 1);
  text += r.replanUnderReview
              ? tr("; its re-plan was under review: Re-plan from step %1 plans it again on this view").arg(r.stepsDone + 1)
              : tr("; Re-plan from step %1 plans the rest on this view").arg(r.stepsDone + 1);
  setStatus(document::Component::Robot, document::Health::Warn, text);
  say(text);
  emit planFacet_.replanChanged();
}

}  // namespace gw::ui
