// Session files of the workbench: save and reopen a sitting (input, frame, task, marker
// corrections, plan draft, recorded dialogue).
#include "session/workbench.h"
#include "core/json_limits.h"

#include "archive/archive.h"
#include "core/files.h"
#include "core/json_limits.h"

#include <QDateTime>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>

#include <algorithm>

namespace gw::ui {
namespace {

constexpr int kSessionVersion = 1;
constexpr std::uint64_t kMaxSessionBytes = 64ull << 20;

QString qs(const std::string& s) { return QString::fromStdString(s); }

}  // namespace

Status Workbench::saveSession(const QString& path) const {
  if (!input_) return makeError("nothing is open: there is no session to save");
  return writeFile(path.toStdString(), sessionDocument().dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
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
  nlohmann::json doc = {{"groundwork_session", kSessionVersion},
                        {"inputs", input_->paths},
                        {"frame", frameIndex_},
                        {"task", task_.toStdString()},
                        {"marker_corrections", corrections},
                        {"object_names", objectNames},
                        {"plan", draft().empty() ? nlohmann::json() : draft().toJson()},
                        {"dialogue", outcome_ ? loop::sessionJson(*outcome_) : nlohmann::json()}};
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
  recoveryDirty_ = false;
  if (auto st = ensureDirectory(QFileInfo(recoveryPath_).absolutePath().toStdString()); !st) return st;
  return writeFile(recoveryPath_.toStdString(), doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

Status Workbench::restoreRecovery(const QString& path) { return openSession(path); }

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
  return openSessionDocument(doc, file);
}

Status Workbench::openSessionDocument(const nlohmann::json& doc, const std::string& file) {
  const auto inputs = doc.value("inputs", nlohmann::json::array());
  QStringList paths;
  if (inputs.is_array())
    for (const auto& p : inputs)
      if (p.is_string()) paths << qs(p.get<std::string>());
  if (paths.isEmpty()) return makeError(file + ": the session names no input");
  pendingSession_ = doc;
  if (!open(paths, {})) {
    pendingSession_ = nullptr;
    return makeError(file + ": " + status(document::Component::Sensor).reason.toStdString());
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
      if (auto st = next->moveMarker(c["object"].get<std::size_t>(), px); !st) say(qs(st.error()));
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
}

}  // namespace gw::ui
