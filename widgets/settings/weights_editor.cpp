#include "settings/weights_editor.h"

#include "confidence/confidence.h"
#include "core/numbers.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>

namespace gw::ui {

WeightsEditor::WeightsEditor(QWidget* parent) : QWidget(parent) {
  auto* l = new QHBoxLayout(this);
  l->setContentsMargins(0, 0, 0, 0);
  preset_ = new QComboBox(this);
  preset_->setObjectName(QStringLiteral("weightsPreset"));
  preset_->addItems({QStringLiteral("default"), QStringLiteral("precision"), QStringLiteral("dynamic"),
                     QStringLiteral("cluttered"), QStringLiteral("custom")});
  preset_->setToolTip(tr("A preset, as in the toolbar, or custom lambdas for H1..H4"));
  l->addWidget(preset_);
  for (std::size_t i = 0; i < lambda_.size(); ++i) {
    l->addWidget(new QLabel(QStringLiteral("H%1").arg(i + 1), this));
    auto* s = new QDoubleSpinBox(this);
    s->setObjectName(QStringLiteral("lambda%1").arg(i + 1));
    s->setLocale(QLocale::c());
    s->setRange(0, 100);
    s->setDecimals(2);
    s->setSingleStep(0.1);
    s->setValue(1);
    s->setToolTip(tr("lambda %1: the weight of H%1 in the confidence").arg(i + 1));
    lambda_[i] = s;
    l->addWidget(s);
  }
  connect(preset_, &QComboBox::currentIndexChanged, this, &WeightsEditor::showPreset);
  showPreset();
}

void WeightsEditor::showPreset() {
  const bool custom = preset_->currentText() == QLatin1String("custom");
  if (!custom)
    if (auto w = confidence::parseWeights(preset_->currentText().toStdString()))
      for (std::size_t i = 0; i < lambda_.size(); ++i) lambda_[i]->setValue(w->lambda[i]);
  for (QDoubleSpinBox* s : lambda_) s->setEnabled(custom);
}

void WeightsEditor::setText(const std::string& text) {
  const auto w = confidence::parseWeights(text);
  if (!w) {
    preset_->setCurrentIndex(0);
    showPreset();
    return;
  }
  const int i = preset_->findText(QString::fromStdString(w->preset));
  preset_->setCurrentIndex(i >= 0 ? i : preset_->findText(QStringLiteral("custom")));
  for (std::size_t k = 0; k < lambda_.size(); ++k) lambda_[k]->setValue(w->lambda[k]);
  showPreset();
  original_ = text;
  originalShown_ = shownText();
}

std::string WeightsEditor::text() const {
  // Unchanged: the text as it came ("1.0,1.0,1,1" stays so, and no new perception follows).
  const std::string shown = shownText();
  return !original_.empty() && shown == originalShown_ ? original_ : shown;
}

std::string WeightsEditor::shownText() const {
  if (preset_->currentText() != QLatin1String("custom")) return preset_->currentText().toStdString();
  std::string out;
  for (const QDoubleSpinBox* s : lambda_) out += (out.empty() ? "" : ",") + formatGeneral(s->value(), 6);
  return out;
}

}  // namespace gw::ui
