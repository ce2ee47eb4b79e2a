#include "dialogue/dialogue_panel.h"
#include "core/qstring.h"

#include "common/resources.h"
#include "dialogue/confidence_chart.h"
#include "session/loop_facet.h"
#include "session/plan_facet.h"
#include "session/settings_facet.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPixmap>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSplitter>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>

namespace gw::ui {
namespace {

QPlainTextEdit* readOnlyText(QWidget* parent, int maxHeight) {
  auto* t = new QPlainTextEdit(parent);
  t->setReadOnly(true);
  t->setLineWrapMode(QPlainTextEdit::NoWrap);
  t->setMaximumHeight(maxHeight);
  QFont mono(QStringLiteral("DejaVu Sans Mono"));
  mono.setStyleHint(QFont::Monospace);
  mono.setPointSizeF(t->font().pointSizeF() * 0.9);
  t->setFont(mono);
  return t;
}

}  // namespace

QColor severityColor(int severity) {
  if (severity >= 5) return QColor(183, 28, 28);
  if (severity == 4) return QColor(229, 57, 53);
  if (severity == 3) return QColor(239, 108, 0);
  if (severity == 2) return QColor(175, 140, 0);
  return QColor(96, 125, 139);
}

QString notesHtml(const std::vector<document::DialogueNote>& notes) {
  QString html;
  for (const auto& n : notes) {
    const bool named = n.stepId.empty() || n.text.rfind("step " + n.stepId, 0) == 0;  // "step 2: ..." already
    const QString step = named ? QString() : QStringLiteral("step %1: ").arg(qs(n.stepId));
    html += QStringLiteral("<div style=\"color:%1\">&#9679; [%2 %3] %4%5</div>")
                .arg(severityColor(n.severity).name(), qs(n.type).toHtmlEscaped())
                .arg(n.severity)
                .arg(step.toHtmlEscaped(), qs(n.text).toHtmlEscaped());
  }
  return html;
}

DialogueCard::DialogueCard(QWidget* parent) : QFrame(parent) {
  setFrameShape(QFrame::StyledPanel);
  setObjectName(QStringLiteral("dialogueCard"));
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 4, 6, 4);
  header_ = new QLabel(this);
  header_->setTextFormat(Qt::RichText);
  header_->setWordWrap(true);
  header_->setToolTip(tr("plan confidence: the supervisor's confidence in this iteration's plan (the chart below).\n"
                         "measurement confidence (in the prompt): each marker's C, from its depth data."));
  layout->addWidget(header_);
  promptToggle_ = new QToolButton(this);
  promptToggle_->setCheckable(true);
  promptToggle_->setArrowType(Qt::RightArrow);
  promptToggle_->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  promptToggle_->setText(tr("Prompt"));
  promptToggle_->setAutoRaise(true);
  layout->addWidget(promptToggle_);
  prompt_ = new QWidget(this);
  auto* promptLayout = new QVBoxLayout(prompt_);
  promptLayout->setContentsMargins(0, 0, 0, 0);
  promptText_ = readOnlyText(prompt_, 220);
  promptLayout->addWidget(promptText_);
  prompt_->setVisible(false);
  layout->addWidget(prompt_);
  auto* row = new QHBoxLayout;
  image_ = new QLabel(this);
  image_->setFixedSize(160, 120);
  image_->setAlignment(Qt::AlignCenter);
  image_->setStyleSheet(QStringLiteral("background: #222; color: #aaa;"));
  row->addWidget(image_, 0, Qt::AlignTop);
  answer_ = readOnlyText(this, 200);
  answer_->setMinimumWidth(120);
  row->addWidget(answer_, 1);
  layout->addLayout(row);
  notes_ = new QLabel(this);
  notes_->setTextFormat(Qt::RichText);
  notes_->setWordWrap(true);
  layout->addWidget(notes_);
  connect(promptToggle_, &QToolButton::toggled, this, &DialogueCard::setPromptExpanded);
}

bool DialogueCard::promptExpanded() const { return prompt_->isVisible() || promptToggle_->isChecked(); }

void DialogueCard::setPromptExpanded(bool on) {
  promptToggle_->setChecked(on);
  promptToggle_->setArrowType(on ? Qt::DownArrow : Qt::RightArrow);
  prompt_->setVisible(on);
}

void DialogueCard::setHighlighted(bool on) {
  setStyleSheet(on ? QStringLiteral("#dialogueCard { border: 2px solid #fbc02d; }") : QString());
}

void DialogueCard::setEntry(const document::DialogueEntry& e) {
  iteration_ = e.iteration;
  QString head = QStringLiteral("<b>%1 %2</b>").arg(e.kind == "fallback" ? tr("Fallback") : tr("Iteration")).arg(e.iteration);
  head += QStringLiteral(" &middot; %1").arg(qs(e.stage));
  if (!e.model.empty()) head += QStringLiteral(" &middot; %1").arg(qs(e.model).toHtmlEscaped());
  if (e.latencyMs > 0 || e.stage != "asking") head += tr(" &middot; %1 ms").arg(e.latencyMs, 0, 'f', 0);
  if (e.usage) head += tr(" &middot; %1 + %2 tokens").arg(e.usage->promptTokens).arg(e.usage->completionTokens);
  // The supervisor's confidence in the plan; the prompt's "measurement confidence" is each
  // marker's C, a different number.
  if (e.confidence >= 0) head += tr(" &middot; plan confidence %1").arg(e.confidence, 0, 'f', 2);
  if (e.executability >= 0) head += tr(" &middot; executability %1").arg(e.executability, 0, 'f', 2);
  if (e.accepted) head += QStringLiteral(" &middot; <span style=\"color:#2e7d32\"><b>%1</b></span>").arg(tr("accepted"));
  header_->setText(head);
  QString prompt = qs(e.system);
  if (!prompt.isEmpty()) prompt += QStringLiteral("\n\n");
  promptText_->setPlainText(prompt + qs(e.prompt));
  if (!e.images.empty()) {
    QPixmap pm;
    const auto& bytes = e.images.front().bytes;
    if (pm.loadFromData(reinterpret_cast<const uchar*>(bytes.data()), static_cast<uint>(bytes.size())))
      image_->setPixmap(pm.scaled(image_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
  } else {
    image_->setText(tr("no image"));
  }
  answer_->setPlainText(e.parsed.is_null() ? qs(e.raw) : qs(document::prettyJson(e.parsed)));
  QString notes;
  if (!e.error.empty())
    notes += QStringLiteral("<div style=\"color:#b71c1c\"><b>%1</b></div>").arg(qs(e.error).toHtmlEscaped());
  if (!e.findings.empty()) notes += QStringLiteral("<div><b>%1</b></div>").arg(tr("Verifier")) + notesHtml(e.findings);
  else if (e.executability >= 0) notes += QStringLiteral("<div style=\"color:#2e7d32\">%1</div>").arg(tr("Verifier: no findings"));
  if (!e.supervisorFeedback.empty() || !e.suggestions.empty()) {
    notes += QStringLiteral("<div><b>%1</b> %2</div>").arg(tr("Supervisor"), qs(e.supervisorFeedback).toHtmlEscaped());
    notes += notesHtml(e.suggestions);
  }
  if (!e.nextPrompt.empty())
    notes += QStringLiteral("<div><i>%1</i> %2</div>").arg(tr("Next prompt:"), qs(e.nextPrompt).toHtmlEscaped());
  notes_->setText(notes);
}

DialoguePanel::DialoguePanel(LoopFacet& loop, const PlanFacet& plan, const SettingsFacet& settings, QWidget* parent)
    : QWidget(parent), loop_(loop), settings_(settings) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* bar = new QHBoxLayout;
  progress_ = new QProgressBar(this);
  progress_->setObjectName(QStringLiteral("loopProgress"));
  progress_->setTextVisible(true);
  bar->addWidget(progress_, 1);
  cancel_ = new QPushButton(icon(QStringLiteral("cancel")), tr("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("cancelLoop"));
  bar->addWidget(cancel_);
  layout->addLayout(bar);
  outcome_ = new QLabel(this);
  outcome_->setWordWrap(true);
  layout->addWidget(outcome_);
  auto* split = new QSplitter(Qt::Vertical, this);
  scroll_ = new QScrollArea(split);
  scroll_->setWidgetResizable(true);
  scroll_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);  // cards wrap to the dock's width
  list_ = new QWidget(scroll_);
  listLayout_ = new QVBoxLayout(list_);
  listLayout_->setContentsMargins(2, 2, 2, 2);
  listLayout_->addStretch(1);
  scroll_->setWidget(list_);
  chart_ = new ConfidenceChart(split);
  chart_->setMaximumHeight(260);
  split->addWidget(scroll_);
  split->addWidget(chart_);
  split->setStretchFactor(0, 4);
  split->setStretchFactor(1, 1);
  split->setSizes({500, 160});
  layout->addWidget(split, 1);

  connect(cancel_, &QPushButton::clicked, &loop_, &LoopFacet::cancel);
  connect(&loop_, &LoopFacet::dialogueChanged, this, &DialoguePanel::refresh);
  connect(&plan, &PlanFacet::stepSelected, this,
          [this, p = &plan](int row) { highlightIteration(p->trace(row).iteration); });
  refresh(-1);
}

void DialoguePanel::syncCards() {
  const auto& entries = loop_.dialogue().entries();
  while (cards_.size() > entries.size()) {
    delete cards_.back();
    cards_.pop_back();
  }
  while (cards_.size() < entries.size()) {
    auto* card = new DialogueCard(list_);
    listLayout_->insertWidget(listLayout_->count() - 1, card);
    cards_.push_back(card);
  }
}

void DialoguePanel::refresh(int entry) {
  const document::DialogueLog& log = loop_.dialogue();
  const auto& entries = log.entries();
  const bool grew = cards_.size() < entries.size();
  syncCards();
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (entry < 0 || static_cast<int>(i) == entry) cards_[i]->setEntry(entries[i]);
  const int maxIt = settings_.get().maxIterations;
  const bool running = loop_.running();
  const int done = static_cast<int>(entries.size());
  if (running) {
    progress_->setRange(0, entries.empty() ? 0 : std::max(maxIt, done));  // busy indicator until the first answer
    progress_->setValue(std::min(std::max(maxIt, done), done));
    progress_->setFormat(tr("iteration %v of at most %m"));
  } else {
    // The loop is over: the bar is full, however few rounds it took (empty when none ran).
    progress_->setRange(0, std::max(1, done));
    progress_->setValue(done);
    progress_->setFormat(done == 0 ? tr("no run yet") : tr("done: %n iteration(s)", "", done));
  }
  cancel_->setEnabled(running);
  outcome_->setText(outcomeText());
  QStringList warnings;
  for (const auto& w : log.warnings()) warnings << qs(w);
  outcome_->setToolTip(warnings.join(QStringLiteral("\n")));
  chart_->setSeries(log.confidenceSeries(), settings_.get().tau, maxIt);
  if (grew && !cards_.empty())  // the newest card's top, once it is laid out
    QTimer::singleShot(0, cards_.back(), [this, card = cards_.back()] { scroll_->verticalScrollBar()->setValue(card->y()); });
}

QString DialoguePanel::outcomeText() const {
  const document::DialogueLog& log = loop_.dialogue();
  if (loop_.running()) return tr("Running: the model answers, the verifier and the supervisor check each answer.");
  if (log.outcome().empty()) return tr("No run yet: write a task and press Run.");
  QString text = log.outcome() == "accepted" ? tr("<b style=\"color:#2e7d32\">Accepted</b>: %1")
                                             : tr("<b style=\"color:#ef6c00\">Needs the operator</b>: %1");
  const QString reason = log.reason().empty()
                             ? (log.outcome() == "accepted"
                                    ? tr("the verifier found no problem and the supervisor's confidence was above the threshold")
                                    : tr("the loop ended without an accepted plan"))
                             : qs(log.reason());
  text = text.arg(reason.toHtmlEscaped());
  if (!log.warnings().empty())
    text += QStringLiteral(" <span style=\"color:#8d6e63\">(%1)</span>").arg(tr("%n warning(s), see the tooltip", "", static_cast<int>(log.warnings().size())));
  return text;
}

void DialoguePanel::highlightIteration(int iteration) {
  for (DialogueCard* c : cards_) {
    const bool on = c->iteration() == iteration;
    c->setHighlighted(on);
    if (on) scroll_->ensureWidgetVisible(c);
  }
}

}  // namespace gw::ui
