// The Workbench's own facets: each implements one facet interface by forwarding to the Workbench
// that owns it, where the work and its state live (workbench*.cpp). Internal to the Workbench:
// panels see the interfaces (input_facet.h, ...), never these.
#pragma once

#include "session/input_facet.h"
#include "session/loop_facet.h"
#include "session/plan_facet.h"
#include "session/scene_facet.h"
#include "session/settings_facet.h"
#include "session/status_facet.h"

namespace gw::ui {

class Workbench;

class WorkbenchInputFacet final : public InputFacet {
 public:
  explicit WorkbenchInputFacet(Workbench& wb) : wb_(wb) {}
  Status open(const QStringList& paths, const sensors::TopicChoice& topics) override;
  void setDiscardConfirmation(std::function<bool(const QString& question)> confirm) override;
  bool hasUnsentEdits() const override;
  const document::OpenedInput* opened() const override;
  int frameCount() const override;
  int frameIndex() const override;
  double frameRateHz() const override;
  bool showFrame(int index) override;
  bool perceiving() const override;
  Status openLive(const QString& url, const rosbridge::RosLiveSourceSettings& topics,
                  LiveProtocol protocol) override;
  bool live() const override;
  const transport::LiveFrameSource* liveSource() const override;
  Status saveSession(const QString& path) override;
  QString sessionFile() const override;
  Status openSession(const QString& path) override;
  Status openArchivedSession(std::int64_t sessionId) override;
  Result<std::vector<std::pair<std::int64_t, QString>>> archivedSessions() const override;
  QString archivePath() const override;

 private:
  Workbench& wb_;
};

class WorkbenchSceneFacet final : public SceneFacet {
 public:
  explicit WorkbenchSceneFacet(Workbench& wb) : wb_(wb) {}
  std::shared_ptr<const document::SceneState> current() const override;
  bool baseIsCamera() const override;
  Status moveMarker(int objectIndex, QPoint pixel) override;
  Status renameObject(int objectIndex, const QString& name, bool fragile) override;
  Status applyCameraToBase(const Eigen::Isometry3d& cameraToBase, const QString& label) override;

 private:
  Workbench& wb_;
};

class WorkbenchLoopFacet final : public LoopFacet {
 public:
  explicit WorkbenchLoopFacet(Workbench& wb) : wb_(wb) {}
  QString task() const override;
  void setTask(const QString& task) override;
  Status run(const QString& task) override;
  void cancel() override;
  bool running() const override;
  const document::DialogueLog& dialogue() const override;
  const std::optional<loop::LoopOutcome>& outcome() const override;

 private:
  Workbench& wb_;
};

class WorkbenchPlanFacet final : public PlanFacet {
 public:
  explicit WorkbenchPlanFacet(Workbench& wb) : wb_(wb) {}
  const document::PlanDraft& draft() const override;
  bool setAction(int row, const QString& text) override;
  bool setDescription(int row, const QString& text) override;
  bool insertStep(int row, const QString& text) override;
  bool removeStep(int row) override;
  bool moveStep(int from, int to) override;
  bool approve(int row) override;
  bool reject(int row) override;
  bool approveAll() override;
  bool rejectAll() override;
  bool canUndo() const override;
  bool canRedo() const override;
  QString undoText() const override;
  void undo() override;
  void redo() override;
  Status send() override;
  QString lastSentPath() const override;
  void stop() override;
  QString targetDescription() const override;
  bool executing() const override;
  int executingStep() const override;
  std::optional<robot::ArmState> armState() const override;
  std::optional<robot::Approval> approvalInForce() const override;
  void selectStep(int row) override;
  int selectedStep() const override;
  StepTrace trace(int row) const override;
  bool canReplan() const override;
  QString replanBlocker() const override;
  int replanFromStepNumber() const override;
  Status replanFromStep() override;
  const ReplanReview* replanReview() const override;
  Status confirmReplan() override;
  Status rejectReplan() override;

 private:
  Workbench& wb_;
};

class WorkbenchStatusFacet final : public StatusFacet {
 public:
  explicit WorkbenchStatusFacet(Workbench& wb) : wb_(wb) {}
  document::ComponentStatus status(document::Component c) const override;

 private:
  Workbench& wb_;
};

class WorkbenchSettingsFacet final : public SettingsFacet {
 public:
  explicit WorkbenchSettingsFacet(Workbench& wb) : wb_(wb) {}
  const WorkbenchSettings& get() const override;
  void set(const WorkbenchSettings& settings) override;

 private:
  Workbench& wb_;
};

}  // namespace gw::ui
