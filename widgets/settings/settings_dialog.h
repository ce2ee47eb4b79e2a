// The settings dialog: model and supervisor backends (base URL, model, API key kept in memory
// unless "remember the key" is ticked, the image format sent to the VLM); robot limits (safe
// zone, max and fragile grip force, clearance) and the segmenter's workspace box; the robot link
// (sim or rosbridge, its topics, the record of sent plans) apart from the operator and approvals;
// confidence weights (a preset or four lambdas), loop limits, the prompts folder and the archive.
// Path fields have a Browse button.
#pragma once

#include "session/workbench_settings.h"

#include <QDialog>

#include <array>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QSpinBox;

namespace gw::ui {

class WeightsEditor;
class WorkspaceEditor;

class SettingsDialog : public QDialog {
  Q_OBJECT

 public:
  explicit SettingsDialog(const WorkbenchSettings& settings, QWidget* parent = nullptr);
  // The settings as edited; check validate() before using them.
  WorkbenchSettings settings() const;

  void accept() override;  // refuses invalid settings, naming the one at fault

 private:
  WorkbenchSettings base_;
  QComboBox *vlmKind_, *slmKind_, *strategy_, *robotTarget_, *imageFormat_;
  QLineEdit *vlmUrl_, *vlmModel_, *vlmKey_, *slmUrl_, *slmModel_, *prompts_, *archive_, *outbox_;
  WeightsEditor* weights_;
  WorkspaceEditor* workspace_;
  QLineEdit *rosUrl_, *rosPlanTopic_, *rosStatusTopic_, *rosStopTopic_, *operator_;
  QLineEdit *rosTargetsTopic_, *rosStartService_, *rosStopService_;
  QCheckBox* rememberKey_;
  QCheckBox* allowUnsigned_;
  QDoubleSpinBox *maxForce_, *fragileForce_, *clearance_, *tau_;
  QDoubleSpinBox *watchRate_, *watchTolerance_;
  std::array<QDoubleSpinBox*, 3> safeMin_{}, safeMax_{};
  QSpinBox* iterations_;
  QLabel* error_;

  QWidget* backendsPage();
  enum class PathKind { Folder, File };
  QWidget* robotPage();
  QWidget* linkPage();
  QWidget* withBrowse(QLineEdit* field, PathKind kind, const QString& caption, const QString& filter);
  QWidget* perceptionPage();
};

}  // namespace gw::ui
