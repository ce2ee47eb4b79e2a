// The dialogue dock: one card per loop iteration (prompt collapsed, the image sent, the VLM's
// answer as pretty JSON, the verifier's findings and the supervisor's feedback in severity
// colours, latency and tokens), the confidence chart, a progress indicator and Cancel.
#pragma once

#include "document/dialogue_log.h"

#include <QFrame>
#include <QWidget>

#include <vector>

class QLabel;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QScrollArea;
class QToolButton;
class QVBoxLayout;

namespace gw::ui {

class ConfidenceChart;
class LoopFacet;
class PlanFacet;
class SettingsFacet;

// One iteration's card.
class DialogueCard : public QFrame {
  Q_OBJECT

 public:
  explicit DialogueCard(QWidget* parent = nullptr);
  void setEntry(const document::DialogueEntry& entry);
  void setHighlighted(bool on);
  bool promptExpanded() const;
  void setPromptExpanded(bool on);
  int iteration() const { return iteration_; }

 private:
  int iteration_ = 0;
  QLabel *header_, *image_, *notes_;
  QWidget* prompt_;
  QToolButton* promptToggle_;
  QPlainTextEdit *promptText_, *answer_;
};

class DialoguePanel : public QWidget {
  Q_OBJECT

 public:
  // Reads the loop and its dialogue, the plan's step selection (to highlight the step's iteration)
  // and the loop limits in the settings; Cancel cancels the loop.
  DialoguePanel(LoopFacet& loop, const PlanFacet& plan, const SettingsFacet& settings, QWidget* parent = nullptr);

  int cardCount() const { return static_cast<int>(cards_.size()); }
  DialogueCard* card(int i) const { return cards_.at(static_cast<std::size_t>(i)); }
  ConfidenceChart& chart() { return *chart_; }
  void highlightIteration(int iteration);
  QString outcomeText() const;

 private:
  LoopFacet& loop_;
  const SettingsFacet& settings_;
  QScrollArea* scroll_;
  QWidget* list_;
  QVBoxLayout* listLayout_;
  std::vector<DialogueCard*> cards_;
  ConfidenceChart* chart_;
  QProgressBar* progress_;
  QPushButton* cancel_;
  QLabel* outcome_;

  void refresh(int entry);
  void syncCards();
};

// Notes in a severity colour, as HTML lines.
QString notesHtml(const std::vector<document::DialogueNote>& notes);
QColor severityColor(int severity);

}  // namespace gw::ui
