#include "settings/workspace_editor.h"

#include "core/numbers.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QLabel>
#include <QLocale>
#include <QVBoxLayout>

namespace gw::ui {

WorkspaceEditor::WorkspaceEditor(QWidget* parent) : QWidget(parent) {
  auto* grid = new QGridLayout(this);
  grid->setContentsMargins(0, 0, 0, 0);
  fixed_ = new QCheckBox(tr("Fixed box (robot base frame)"), this);
  fixed_->setObjectName(QStringLiteral("workspaceFixed"));
  fixed_->setToolTip(tr("Off: the arm's reach above the support plane when the camera is calibrated, "
                        "else everything the sensor sees"));
  grid->addWidget(fixed_, 0, 0, 1, 4);
  grid->addWidget(new QLabel(tr("from"), this), 1, 1);
  grid->addWidget(new QLabel(tr("to"), this), 1, 2);
  for (int a = 0; a < 3; ++a) {
    grid->addWidget(new QLabel(QString(QChar("xyz"[a])), this), a + 2, 0);
    for (int end = 0; end < 2; ++end) {
      auto* s = new QDoubleSpinBox(this);
      s->setLocale(QLocale::c());
      s->setRange(-20, 20);
      s->setDecimals(3);
      s->setSingleStep(0.05);
      s->setSuffix(tr(" m"));
      s->setObjectName(QStringLiteral("workspace%1%2").arg(end ? QStringLiteral("Max") : QStringLiteral("Min")).arg(QChar("xyz"[a])));
      (end ? max_ : min_)[static_cast<std::size_t>(a)] = s;
      grid->addWidget(s, a + 2, 1 + end);
    }
  }
  showBox({Eigen::Vector3d(0, -0.6, -0.05), Eigen::Vector3d(1.0, 0.6, 0.6)});
  connect(fixed_, &QCheckBox::toggled, this, &WorkspaceEditor::enableBoxes);
  enableBoxes();
}

void WorkspaceEditor::showBox(const segmentation::WorkspaceBox& box) {
  for (std::size_t a = 0; a < 3; ++a) {
    min_[a]->setValue(box.min[static_cast<int>(a)]);
    max_[a]->setValue(box.max[static_cast<int>(a)]);
  }
}

void WorkspaceEditor::enableBoxes() {
  for (std::size_t a = 0; a < 3; ++a) {
    min_[a]->setEnabled(fixed_->isChecked());
    max_[a]->setEnabled(fixed_->isChecked());
  }
}

void WorkspaceEditor::setText(const std::string& text) {
  std::optional<segmentation::WorkspaceBox> box;
  if (!text.empty())
    if (auto parsed = segmentation::parseWorkspace(text)) box = *parsed;
  fixed_->setChecked(box.has_value());
  if (box) showBox(*box);
  enableBoxes();
  original_ = box ? text : std::string();
  originalShown_ = shownText();
}

void WorkspaceEditor::setSuggestion(const segmentation::WorkspaceBox& box) {
  if (!fixed_->isChecked()) showBox(box);
}

std::string WorkspaceEditor::text() const {
  if (!fixed_->isChecked()) return "";
  std::string shown = shownText();
  // Unchanged: the text as it came (so "0,-1,0,1,1,1" does not come back as "0.000,-1.000,..."
  // and count as a new workspace, which would perceive the frame again).
  return !original_.empty() && shown == originalShown_ ? original_ : shown;
}

std::string WorkspaceEditor::shownText() const {
  std::string out;
  for (const auto* list : {&min_, &max_})
    for (const QDoubleSpinBox* s : *list) out += (out.empty() ? "" : ",") + formatFixed(s->value(), 3);
  return out;
}

WorkspaceDialog::WorkspaceDialog(const std::string& current, const std::optional<segmentation::WorkspaceBox>& used,
                                 QWidget* parent)
    : QDialog(parent) {
  setWindowTitle(tr("Workspace"));
  auto* layout = new QVBoxLayout(this);
  auto* about = new QLabel(tr("The box the built-in segmenter looks for objects in, drawn amber in the 3D view. "
                              "The frame is perceived again with it."),
                           this);
  about->setWordWrap(true);
  layout->addWidget(about);
  editor_ = new WorkspaceEditor(this);
  editor_->setText(current);
  if (used) editor_->setSuggestion(*used);
  layout->addWidget(editor_);
  error_ = new QLabel(this);
  error_->setStyleSheet(QStringLiteral("color: #c62828;"));
  error_->setWordWrap(true);
  layout->addWidget(error_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  layout->addWidget(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &WorkspaceDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &WorkspaceDialog::reject);
}

std::string WorkspaceDialog::text() const { return editor_->text(); }

void WorkspaceDialog::accept() {
  const std::string t = text();
  if (!t.empty())
    if (auto box = segmentation::parseWorkspace(t); !box) {
      error_->setText(QString::fromStdString(box.error()));
      return;
    }
  QDialog::accept();
}

}  // namespace gw::ui
