// The segmenter's workspace box as the operator edits it: "the default" (the arm's reach above the
// support when the camera is calibrated, else everything the sensor sees) or a fixed box of the
// robot base frame given by its two corners in metres. Used by the settings dialog and by the 3D
// view's "Workspace..." dialog; both write WorkbenchSettings::workspace's text form.
#pragma once

#include "segmentation/segmentation.h"

#include <QDialog>
#include <QWidget>

#include <array>
#include <optional>
#include <string>

class QCheckBox;
class QDoubleSpinBox;
class QLabel;

namespace gw::ui {

class WorkspaceEditor : public QWidget {
  Q_OBJECT

 public:
  explicit WorkspaceEditor(QWidget* parent = nullptr);
  // "" (the default) or "xmin,ymin,zmin,xmax,ymax,zmax"; a text parseWorkspace refuses shows the
  // default.
  void setText(const std::string& text);
  std::string text() const;
  // The box shown while "fixed" is off (what the segmenter used last), so that ticking it starts there.
  void setSuggestion(const segmentation::WorkspaceBox& box);
  QCheckBox& fixedToggle() { return *fixed_; }
  QDoubleSpinBox& minBox(int axis) { return *min_[static_cast<std::size_t>(axis)]; }
  QDoubleSpinBox& maxBox(int axis) { return *max_[static_cast<std::size_t>(axis)]; }

 private:
  QCheckBox* fixed_;
  std::array<QDoubleSpinBox*, 3> min_{}, max_{};
  std::string original_, originalShown_;  // the text set and how the boxes showed it
  void showBox(const segmentation::WorkspaceBox& box);
  void enableBoxes();
  std::string shownText() const;
};

// A small dialog around a WorkspaceEditor, opened from the 3D view.
class WorkspaceDialog : public QDialog {
  Q_OBJECT

 public:
  // `current`: the setting's text; `used`: the box the segmenter used last, when it used one.
  WorkspaceDialog(const std::string& current, const std::optional<segmentation::WorkspaceBox>& used,
                  QWidget* parent = nullptr);
  std::string text() const;
  WorkspaceEditor& editor() { return *editor_; }
  void accept() override;  // refuses a box whose minimum is not below its maximum

 private:
  WorkspaceEditor* editor_;
  QLabel* error_;
};

}  // namespace gw::ui
