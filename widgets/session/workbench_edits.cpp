// The workbench's scene edits (moving a marker, naming an object, applying a calibration, each
// one undo step) and the verifier that judges the plan on the edited scene, and the state that
// follows the input: a clean start for a new input, the supervisor's status recomputed from the
// document, the session file.
#include "session/workbench.h"
#include "core/qstring.h"

#include "calibration/rebased_source.h"
#include "plan/format.h"

#include <QUndoCommand>

#include <algorithm>
#include <functional>

namespace gw::ui {
namespace {

// An edit of the scene on the plan editor's undo stack: `apply(true)` redoes it, `apply(false)`
// undoes it. The first redo is the edit itself, already applied when it is pushed.
class SceneEditCommand : public QUndoCommand {
 public:
  SceneEditCommand(const QString& label, std::function<void(bool)> apply)
      : QUndoCommand(label), apply_(std::move(apply)) {}
  void undo() override { apply_(false); }
  void redo() override {
    if (!first_) apply_(true);
    first_ = false;
  }

 private:
  std::function<void(bool)> apply_;
  bool first_ = true;
};

}  // namespace

bool Workbench::hasUnsentEdits() const {
  return !editing_.undoStack().isClean() && !draft().empty();
}

bool Workbench::baseIsCamera() const {
  if (!scene_ || !input_ || !input_->source) return false;
  if (dynamic_cast<const calibration::RebasedSource*>(input_->source.get())) return false;
  return scene_->frame().cameraToBase.isApprox(Eigen::Isometry3d::Identity(), 1e-9);
}

void Workbench::startAfresh(const QString& why) {
  if (!draft().empty()) {
    const nlohmann::json planJson = draft().toJson();
    recordDecision("reject", "set aside: " + why.toStdString(), planJson, nlohmann::json());
  }
  replan_.reset();
  lastRun_.reset();
  watchedView_.reset();
  editing_.clearPlan();
  dialogue_.clear();
  outcome_.reset();
  lastSent_.clear();
  selectStep(-1);
  setSessionFile(QString());
  emit loopFacet_.dialogueChanged(-1);
  emit planFacet_.startedAfresh(why);
  emit planFacet_.replanChanged();
  // What the last run, execution or model error said was about the old input.
  modelStatusFromSettings();
  if (!lastLink_.reason.isEmpty()) setStatus(document::Component::Robot, lastLink_.health, lastLink_.reason);
  recomputeSupervisorStatus();
}

void Workbench::setSessionFile(const QString& path) {
  if (sessionFile_ == path) return;
  sessionFile_ = path;
  emit inputFacet_.sessionFileChanged(path);
}

// The supervisor's status says what the loop decided and whether the draft in the editor is
// still that plan: an edit that brings findings turns an "accepted" into a warning.
void Workbench::recomputeSupervisorStatus() {
  if (running()) return;
  const document::PlanDraft& d = draft();
  const QString findings = d.verification().findings.empty()
                               ? QString()
                               : tr("the plan in the editor has %n verifier finding(s)", "",
                                    static_cast<int>(d.verification().findings.size()));
  const std::string outcome = dialogue_.outcome();
  QString reason = qs(dialogue_.reason());
  if (outcome.empty()) {
    if (d.empty()) setStatus(document::Component::Supervisor, document::Health::Ok, tr("idle: no run yet"));
    else
      setStatus(document::Component::Supervisor, findings.isEmpty() ? document::Health::Ok : document::Health::Warn,
                findings.isEmpty() ? tr("no run checked this plan; the verifier finds nothing") : findings);
    return;
  }
  if (outcome == "accepted") {
    if (reason.isEmpty()) reason = tr("the verifier found no problem and the supervisor's confidence was above the threshold");
    if (findings.isEmpty()) setStatus(document::Component::Supervisor, document::Health::Ok, tr("accepted: %1").arg(reason));
    else setStatus(document::Component::Supervisor, document::Health::Warn, tr("accepted by the loop, but %1 since").arg(findings));
    return;
  }
  if (reason.isEmpty()) reason = tr("the loop ended without an accepted plan");
  setStatus(document::Component::Supervisor, document::Health::Warn, tr("needs the operator: %1").arg(reason));
}

document::PlanDraft::Verifier Workbench::makeVerifier() const {
  if (!scene_) return {};
  auto scene = scene_;
  const std::string task = task_.toStdString();
  // Under a re-plan, the executed prefix's settings (its first K steps ran: approve --from-step's).
  const plan::VerifierSettings vs = replan_ ? replan_->settings : settings_.verifierSettings();
  // A marker the operator moved: a step still aimed (in x-y, within 3 cm) where it was, and not
  // where it is now, is flagged, since the plan was made for the old point.
  struct Moved {
    std::string name;
    Eigen::Vector3d from, to;
  };
  std::vector<Moved> moved;
  for (const auto& [index, from] : movedFrom_)
    if (index < scene->markers().size() && scene->markers()[index].hasMarker()) {
      const Eigen::Vector3d to = scene->markers()[index].marker().base;
      if ((to - from).head<2>().norm() > 0.02) moved.push_back({scene->markers()[index].object.name, from, to});
    }
  return [scene, task, vs, moved](const plan::Plan& p) {
    plan::Verification v = plan::verifyPlan(p, scene->planScene(), task, vs);
    for (const auto& step : p.steps) {
      if (!step.parse.ok() || !step.parse.action->position) continue;
      const Eigen::Vector3d at = *step.parse.action->position;
      for (const auto& m : moved) {
        if ((at - m.from).head<2>().norm() > 0.03 || (at - m.to).head<2>().norm() <= 0.03) continue;
        plan::Finding f;
        f.type = plan::FindingType::Parameter;
        f.kind = "target_of_moved_marker";
        f.stepId = step.id;
        f.message = "step " + step.id + " aims at " + plan::formatPoint(at) + ", where " + m.name +
                    "'s marker was before the operator moved it to " + plan::formatPoint(m.to);
        f.suggestion = "set the step's coordinates to the moved marker, or run the loop again";
        f.severity = 4;
        v.findings.push_back(std::move(f));
        v.taskSuccess = false;
      }
    }
    return v;
  };
}

Status Workbench::moveMarker(int objectIndex, QPoint pixel) {
  if (!scene_) return refuse(tr("no scene: open an input first"));
  if (running()) return refuse(tr("the loop is running: move the marker when it ends"));
  if (objectIndex < 0 || objectIndex >= static_cast<int>(scene_->markers().size()))
    return refuse(tr("no object to move the marker of"));
  const auto index = static_cast<std::size_t>(objectIndex);
  const markers::ObjectMarker before = scene_->markers()[index];
  std::optional<cv::Point> beforePx;
  if (auto c = scene_->corrections().find(index); c != scene_->corrections().end()) beforePx = c->second;
  auto next = std::make_shared<document::SceneState>(*scene_);
  if (auto st = next->moveMarker(index, cv::Point(pixel.x(), pixel.y())); !st) return refuse(qs(st.error()));
  if (before.hasMarker() && !movedFrom_.count(index)) movedFrom_[index] = before.marker().base;
  scene_ = next;
  const markers::ObjectMarker after = scene_->markers()[index];
  const std::optional<cv::Point> afterPx = cv::Point(pixel.x(), pixel.y());
  say(tr("%1 re-picked by the operator: %2; run again to re-query the model (Ctrl+Z undoes the move)")
          .arg(qs(after.object.name), qs(markers::markerLabel(after))));
  editing_.draft().markersChanged(makeVerifier());
  emit sceneFacet_.sceneChanged(false);
  // Undo and redo put the marker back as it was, provided the object is still the one moved
  // (a newer frame may have replaced the scene since).
  const int frame = frameIndex_;
  auto restore = [this, index, frame](const markers::ObjectMarker& m, std::optional<cv::Point> px, const QString& what) {
    if (!scene_ || frame != frameIndex_ || index >= scene_->markers().size() ||
        scene_->markers()[index].object.label != m.object.label)
      return say(tr("the moved marker's frame is gone: nothing to undo"));
    auto state = std::make_shared<document::SceneState>(*scene_);
    if (auto st = state->restoreMarker(index, m, px); !st) return say(qs(st.error()));
    scene_ = state;
    say(what.arg(qs(m.object.name), qs(markers::markerLabel(m))));
    editing_.draft().markersChanged(makeVerifier());
    emit sceneFacet_.sceneChanged(false);
  };
  editing_.undoStack().push(new SceneEditCommand(
      tr("move the marker of %1").arg(qs(after.object.name)),
      [restore, before, beforePx, after, afterPx](bool redo) {
        if (redo) restore(after, afterPx, tr("%1's marker moved again: %2"));
        else restore(before, beforePx, tr("%1's marker is back: %2"));
      }));
  return {};
}

void Workbench::undo() {
  if (running()) return (void)refuse(tr("the loop is running: undo when it ends"));
  editing_.undoStack().undo();
}

void Workbench::redo() {
  if (running()) return (void)refuse(tr("the loop is running: redo when it ends"));
  editing_.undoStack().redo();
}

Status Workbench::renameObject(int objectIndex, const QString& name, bool fragile) {
  if (!scene_) return refuse(tr("no scene: open an input first"));
  if (running()) return refuse(tr("the loop is running: name the object when it ends"));
  if (objectIndex < 0 || objectIndex >= static_cast<int>(scene_->markers().size()))
    return refuse(tr("no object to name"));
  const auto index = static_cast<std::size_t>(objectIndex);
  const segmentation::ObjectInfo before = scene_->markers()[index].object;
  // Applies a name to the object, provided it still carries `expected` (a newer frame may have
  // replaced the scene since the edit).
  auto apply = [this, index](const segmentation::ObjectInfo& info, const std::string& expected) -> Status {
    if (!scene_ || index >= scene_->markers().size() || scene_->markers()[index].object.name != expected)
      return refuse(tr("the object is gone from the scene: nothing to undo"));
    auto next = std::make_shared<document::SceneState>(*scene_);
    if (auto st = next->renameObject(index, info.name, info.fragile); !st) return refuse(qs(st.error()));
    scene_ = next;
    say(tr("object %1 is now %2%3").arg(index + 1).arg(qs(info.name), info.fragile ? tr(" (fragile)") : QString()));
    editing_.draft().markersChanged(makeVerifier());
    emit sceneFacet_.sceneChanged(false);
    return {};
  };
  if (auto st = apply({before.label, name.toStdString(), fragile}, before.name); !st) return st;
  const segmentation::ObjectInfo after = scene_->markers()[index].object;
  editing_.undoStack().push(new SceneEditCommand(tr("name %1").arg(qs(after.name)), [apply, before, after](bool redo) {
    (void)(redo ? apply(after, before.name) : apply(before, after.name));
  }));
  return {};
}

Status Workbench::applyCameraToBase(const Eigen::Isometry3d& cameraToBase, const QString& label) {
  if (!scene_ || !input_ || !input_->source) return refuse(tr("open and perceive a frame first"));
  if (input_->kind == document::kLiveKind)
    return refuse(tr("a live stream's frames carry their own camera pose: calibrate a recorded frame"));
  if (perceiving() || running() || execution_.running())
    return refuse(tr("busy: wait for the perception, the loop or the execution to end"));
  const std::shared_ptr<sensors::FrameSource> before = input_->source;
  const std::shared_ptr<sensors::FrameSource> after =
      calibration::rebaseSource(before, scene_->frame().cameraToBase, cameraToBase, label.toStdString());
  const std::vector<std::string> paths = input_->paths;
  // Puts `source` in place and perceives the frame again, provided the input is still the one
  // calibrated (another opened since has nothing to undo).
  auto apply = [this, paths](const std::shared_ptr<sensors::FrameSource>& source, const QString& what) -> Status {
    if (!input_ || input_->paths != paths) return refuse(tr("the calibrated input is no longer open: nothing to undo"));
    if (perceiving() || running()) return refuse(tr("busy: wait for the perception or the loop to end"));
    input_->source = source;
    say(what);
    startPerception(std::max(0, frameIndex_));
    return {};
  };
  if (auto st = apply(after, tr("camera_to_base: %1").arg(label)); !st) return st;
  editing_.undoStack().push(new SceneEditCommand(tr("calibrate (%1)").arg(label), [apply, before, after, label](bool redo) {
    (void)(redo ? apply(after, tr("camera_to_base: %1").arg(label)) : apply(before, tr("calibration undone: %1").arg(label)));
  }));
  return {};
}

}  // namespace gw::ui
