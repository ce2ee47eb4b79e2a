// The confidence weights as the settings dialog edits them: the presets the toolbar lists
// (default, precision, dynamic, cluttered) or "custom" with its four lambdas (H1..H4) in spin
// boxes; the preset's lambdas are shown, greyed, so the operator sees what a preset means.
#pragma once

#include <QWidget>

#include <array>
#include <string>

class QComboBox;
class QDoubleSpinBox;

namespace gw::ui {

class WeightsEditor : public QWidget {
  Q_OBJECT

 public:
  explicit WeightsEditor(QWidget* parent = nullptr);
  // A preset name or "l1,l2,l3,l4"; a text parseWeights refuses shows "default".
  void setText(const std::string& text);
  std::string text() const;  // the preset's name, or the four lambdas joined by commas
  QComboBox& presetBox() { return *preset_; }
  QDoubleSpinBox& lambdaBox(int i) { return *lambda_[static_cast<std::size_t>(i)]; }

 private:
  QComboBox* preset_;
  std::array<QDoubleSpinBox*, 4> lambda_{};
  std::string original_, originalShown_;  // the text set and how the editor showed it
  void showPreset();
  std::string shownText() const;
};

}  // namespace gw::ui
