// Session files of the workbench: save and reopen a sitting (input, frame, task, marker
// corrections, plan draft, recorded dialogue).
#include "session/workbench.h"
#include "core/qstring.h"
#include "core/json_limits.h"

#include "archive/archive.h"
#include "calibration/rebased_source.h"
#include "core/files.h"
#include "core/json_limits.h"

#include <QDateTime>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>

#include <algorithm>
#include <cmath>

namespace gw::ui {
namespace {

constexpr int kSessionVersion = 1;
constexpr std::uint64_t kMaxSessionBytes = 64ull << 20;

}  // namespace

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

namespace {

nlohmann::json matrixJson(const Eigen::Isometry3d& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(t.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

// A rigid 4x4 (rows of numbers, an orthonormal rotation, last row 0 0 0 1), else an error.
Result<Eigen::Isometry3d> matrixFromJson(const nlohmann::json& j, const std::string& what) {
  Eigen::Matrix4d m;
  if (!j.is_array() || j.size() != 4) return makeError(what + ": not a 4x4 matrix");
  for (int r = 0; r < 4; ++r) {
    const auto& row = j[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4) return makeError(what + ": not a 4x4 matrix");
    for (int c = 0; c < 4; ++c) {
      if (!row[static_cast<std::size_t>(c)].is_number()) return makeError(what + ": a matrix entry is not a number");
      m(r, c) = row[static_cast<std::size_t>(c)].get<double>();
      if (!std::isfinite(m(r, c))) return makeError(what + ": a matrix entry is not finite");
    }
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if (!(R * R.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0 ||
      !m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)))
    return makeError(what + ": not a rigid transform");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = m;
  return t;
}

}  // namespace

nlohmann::json Workbench::sessionDocument() const {
  nlohmann::json corrections = nlohmann::json::array();
  if (scene_)
    for (const auto& [object, px] : scene_->corrections())
      if (object < scene_->markers().size())
        corrections.push_back({{"object", object}, {"name", scene_->markers()[object].object.name}, {"px", {px.x, px.y}}});
  nlohmann::json objectNames = nlohmann::json::array();  // as the operator named them
  if (scene_)
    for (const auto& m : scene_->markers()) objectNames.push_back({{"name", m.object.name}, {"fragile", m.object.fragile}});
  nlohmann::json doc = {{"groundwork_session", kSessionVersion},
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
    doc["calibration"] = {{"correction", matrixJson(rebased->correction())},
                          {"label", rebased->label()},
                          {"camera_to_base", scene_ ? matrixJson(scene_->frame().cameraToBase) : nlohmann::json()}};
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
  if (recoveryPath_.isEmpty() || !input_ || !pendingSession_.is_null()) return {};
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
  const std::string file = path.toStdString();
  auto text = readFile(file, kMaxSessionBytes);
  if (!text) return Error{text.error()};
  auto parsed = parseJsonBounded(*text, file, 256);  // a session nested a million deep is refused as it is read
  if (!parsed) return Error{parsed.error()};
  const nlohmann::json doc = std::move(parsed).value();
  if (!doc.is_object() || !doc.contains("groundwork_session"))
    return makeError(file + ": not a Groundwork session file");
  if (!doc["groundwork_session"].is_number_integer() || doc["groundwork_session"].get<int>() > kSessionVersion)
    return makeError(file + ": written by a newer Groundwork");
  if (auto st = openSessionDocument(doc, file); !st) return st;
  if (path != recoveryPath_) setSessionFile(QFileInfo(path).absoluteFilePath());
  return {};
}

Status Workbench::openSessionDocument(const nlohmann::json& doc, const std::string& origin) {
  const std::string& file = origin;
  const auto inputs = doc.value("inputs", nlohmann::json::array());
  QStringList paths;
  if (inputs.is_array())
    for (const auto& p : inputs)
      if (p.is_string()) paths << qs(p.get<std::string>());
  if (paths.isEmpty()) return makeError(file + ": the session names no input");
  pendingCalibration_.reset();
  if (doc.contains("calibration") && doc["calibration"].is_object()) {
    const nlohmann::json& c = doc["calibration"];
    auto correction = matrixFromJson(c.value("correction", nlohmann::json()), file + ": calibration.correction");
    if (!correction) return Error{correction.error()};
    const nlohmann::json label = c.value("label", nlohmann::json("calibrated"));
    pendingCalibration_.emplace(*correction, label.is_string() ? label.get<std::string>() : std::string("calibrated"));
  }
  pendingSession_ = doc;
  if (auto st = open(paths, {}); !st) {
    pendingSession_ = nullptr;
    pendingCalibration_.reset();
    return makeError(file + ": " + st.error());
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
      {"groundwork_session", kSessionVersion},
      {"inputs", nlohmann::json::array({session->sceneRef})},
      {"task", session->task},
      {"plan", session->finalPlan},
      {"dialogue", {{"iterations", iterations}, {"outcome", session->outcome}, {"reason", session->outcomeReason}}}};
  const std::string origin = archivePath().toStdString() + ", session " + std::to_string(id);
  if (session->sceneRef.empty() || !QFileInfo::exists(qs(session->sceneRef)))
    return makeError(origin + ": its input " + (session->sceneRef.empty() ? "is not recorded" : session->sceneRef + " is gone"));
  return openSessionDocument(doc, origin);
}

void Workbench::applyPendingSession() {
  nlohmann::json doc = std::move(pendingSession_);
  pendingSession_ = nullptr;
  const int frame = doc.contains("frame") && doc["frame"].is_number_integer() ? doc["frame"].get<int>() : -1;
  if (frame >= 0 && frame != frameIndex_ && frame < frameCount()) {
    pendingSession_ = doc;  // perceive the session's own frame first
    startPerception(frame);
    return;
  }
  if (doc.contains("task") && doc["task"].is_string()) task_ = qs(doc["task"].get<std::string>());
  const auto corrections = doc.value("marker_corrections", nlohmann::json::array());
  if (corrections.is_array() && scene_) {
    auto next = std::make_shared<document::SceneState>(*scene_);
    for (const auto& c : corrections) {
      if (!c.is_object() || !c.contains("object") || !c["object"].is_number_unsigned() || !c.contains("px") ||
          !c["px"].is_array() || c["px"].size() != 2 || !c["px"][0].is_number() || !c["px"][1].is_number())
        continue;
      const cv::Point px(static_cast<int>(c["px"][0].get<double>()), static_cast<int>(c["px"][1].get<double>()));
      const auto index = c["object"].get<std::size_t>();
      if (index < next->markers().size() && next->markers()[index].hasMarker() && !movedFrom_.count(index))
        movedFrom_[index] = next->markers()[index].marker().base;
      if (auto st = next->moveMarker(index, px); !st) say(qs(st.error()));
    }
    const auto names = doc.value("object_names", nlohmann::json::array());
    for (std::size_t i = 0; names.is_array() && i < names.size() && i < next->markers().size(); ++i) {
      const auto& n = names[i];
      if (!n.is_object() || !n.contains("name") || !n["name"].is_string() || !n.contains("fragile") || !n["fragile"].is_boolean())
        continue;
      const segmentation::ObjectInfo& now = next->markers()[i].object;
      if (now.name == n["name"].get<std::string>() && now.fragile == n["fragile"].get<bool>()) continue;
      if (auto st = next->renameObject(i, n["name"].get<std::string>(), n["fragile"].get<bool>()); !st) say(qs(st.error()));
    }
    scene_ = next;
  }
  if (doc.contains("dialogue") && !doc["dialogue"].is_null()) {
    const auto format = document::parseImageFormat(settings_.imageFormat);
    if (auto images = scene_ ? scene_->promptImages(format ? *format : document::ImageFormat::Png)
                             : Result<std::vector<models::ChatImage>>(makeError("no scene")))
      dialogue_.setImages(*images);
    if (auto st = dialogue_.applySessionJson(doc["dialogue"]); !st) say(qs(st.error()));
    emit loopFacet_.dialogueChanged(-1);
  }
  if (doc.contains("plan") && !doc["plan"].is_null()) {
    auto plan = plan::planFromJson(doc["plan"], "the session's plan");
    if (plan) editing_.loadPlan(*plan, -1);
    else say(qs(plan.error()));
  }
  editing_.draft().markersChanged(makeVerifier());
  emit sceneFacet_.sceneChanged(false);  // the session's marker moves and names
  recomputeSupervisorStatus();
  say(tr("Session restored: %1").arg(qs(doc.value("task", std::string()))));
  if (doc.contains("recovery") && doc["recovery"].is_object() && doc["recovery"].contains("stopped_run"))
    restoreStoppedRun(doc["recovery"]["stopped_run"]);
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

// Every field checked: a recovery file is outside input like any session file. A record that
// does not hold is said and dropped (the session itself is restored all the same).
void Workbench::restoreStoppedRun(const nlohmann::json& r) {
  auto bad = [this](const QString& why) { say(tr("the recovery file's stopped run is not restored: %1").arg(why)); };
  if (!scene_) return bad(tr("no scene was restored"));
  if (!r.is_object() || !r.contains("plan") || !r.contains("steps_done") || !r.contains("target"))
    return bad(tr("it needs plan, steps_done and target"));
  auto plan = plan::planFromJson(r["plan"], "the stopped run's plan");
  if (!plan) return bad(qs(plan.error()));
  if (!r["steps_done"].is_number_unsigned() || r["steps_done"].get<std::uint64_t>() < 1 ||
      r["steps_done"].get<std::uint64_t>() >= plan->steps.size())
    return bad(tr("steps_done must be 1..%1 (the plan has %2 steps)").arg(plan->steps.size() - 1).arg(plan->steps.size()));
  if (!r["target"].is_string() || r["target"].get<std::string>().empty() || r["target"].get<std::string>().size() > 2048)
    return bad(tr("target must be the robot's description"));
  const bool ended = !r.contains("ended") || !r["ended"].is_boolean() || r["ended"].get<bool>();
  const bool underReview =
      r.contains("replan_under_review") && r["replan_under_review"].is_boolean() && r["replan_under_review"].get<bool>();
  const std::size_t done = static_cast<std::size_t>(r["steps_done"].get<std::uint64_t>());
  lastRun_ = RunRecord{r["plan"], scene_, done, true, false, qs(r["target"].get<std::string>()), true};
  QString text = tr("Before Groundwork ended, steps 1..%1 of the last run ran on %2")
                     .arg(done)
                     .arg(lastRun_->target);
  if (!ended) text += tr(" (it was still running: the arm may have begun step %1)").arg(done + 1);
  text += underReview ? tr("; its re-plan was under review: Re-plan from step %1 plans it again on this view").arg(done + 1)
                      : tr("; Re-plan from step %1 plans the rest on this view").arg(done + 1);
  setStatus(document::Component::Robot, document::Health::Warn, text);
  say(text);
  emit planFacet_.replanChanged();
}

}  // namespace gw::ui
