#include "commands/window_options.h"
#include "commands/options.h"

#include "prompts/prompt_builder.h"
#include "taskbar/task_bar.h"
#include "window/main_window.h"

#include <QLineEdit>

namespace gw::app {

void addWindowOptions(QCommandLineParser& p) {
  p.addOptions({
      {"task", "The task text, e.g. \"pick up the mug\".", "TEXT"},
      {"backend", "Model backend: offline (the built-in rule-based planner), openai or ollama.", "NAME"},
      {"model", "Model name on the server (openai, ollama).", "NAME"},
      {"base-url", "Server base URL (default $OPENAI_BASE_URL / $OLLAMA_HOST).", "URL"},
      {"strategy", QString::fromStdString("Prompt strategy: " + prompts::vlmStrategyList() + "."), "NAME"},
  });
}

Status applyWindowOptions(const QCommandLineParser& p, MainWindow& window) {
  ui::WorkbenchSettings s = window.workbench().settings().get();
  if (p.isSet("backend")) s.vlm.kind = opt(p, "backend");
  if (p.isSet("model")) s.vlm.model = opt(p, "model");
  if (p.isSet("base-url")) s.vlm.baseUrl = opt(p, "base-url");
  if (p.isSet("strategy")) s.strategy = opt(p, "strategy");
  if (auto st = s.validate(); !st) return st;
  window.workbench().settings().set(s);
  window.taskBar().syncFromSettings();
  if (p.isSet("task")) {
    window.workbench().loop().setTask(p.value("task"));
    window.taskBar().taskEdit().setText(p.value("task"));
  }
  return {};
}

}  // namespace gw::app
