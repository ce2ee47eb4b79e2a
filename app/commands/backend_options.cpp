#include "commands/backend_options.h"

#include "commands/cli.h"

#include <cstdio>

namespace gw::app {

namespace {

QString name(const ModelOptions& o, const char* option) { return QString::fromStdString(o.prefix + option); }

std::string value(const QCommandLineParser& p, const ModelOptions& o, const char* option) {
  return opt(p, (o.prefix + option).c_str());
}

}  // namespace

void addModelOptions(QCommandLineParser& p, const ModelOptions& o) {
  const QString role = QString::fromStdString(o.role);
  QCommandLineOption backend(name(o, "backend"), QString::fromStdString(o.kinds), "NAME");
  if (!o.defaultKind.empty()) backend.setDefaultValue(QString::fromStdString(o.defaultKind));
  p.addOption(backend);
  p.addOption({name(o, "base-url"), "The base URL of " + role + "'s server (openai: up to /v1, default "
               "$OPENAI_BASE_URL or https://api.openai.com/v1; ollama: default $OLLAMA_HOST or "
               "http://127.0.0.1:11434).", "URL"});
  p.addOption({name(o, "model"), "The model name of " + role + " on its server.", "NAME"});
  p.addOption({name(o, "replay"), "Answer " + role + "'s calls from this recorded session (--" + name(o, "backend") +
               " replay).", "FILE"});
  if (o.record) p.addOption({name(o, "record"), "Record " + role + "'s calls into this session file.", "FILE"});
  if (!o.prefix.empty()) return;
  p.addOption({"timeout", "Seconds allowed per model call (default 300).", "SECONDS", "300"});
  if (o.attempts) p.addOption({"attempts", "Attempts on connection errors, 429 and 5xx (default 4).", "N", "4"});
  if (o.stream) p.addOption({"stream", "Stream the answer (server-sent events / Ollama chunks) and echo it to stderr."});
  if (o.structured)
    p.addOption({"structured", "How the schema reaches the server: auto (default), json_schema, json_object, "
                 "instruction.", "MODE", "auto"});
}

ModelOptions supervisorModelOptions() {
  ModelOptions m;
  m.prefix = "supervisor-";
  m.role = "the supervisor";
  m.kinds = "The supervisor model (SLM): openai, ollama or replay; none (default) leaves the verifier alone.";
  return m;
}

Result<std::optional<models::BackendConfig>> supervisorConfig(const QCommandLineParser& p) {
  const ModelOptions o = supervisorModelOptions();
  if (!p.isSet("supervisor-backend") && !p.isSet("supervisor-replay")) return std::optional<models::BackendConfig>();
  auto c = modelConfig(p, o);
  if (!c) return Error{c.error()};
  if (c->kind == "offline") return makeError("--supervisor-backend offline: the offline planner plans, it cannot supervise");
  return std::optional<models::BackendConfig>(*c);
}

Result<models::BackendConfig> modelConfig(const QCommandLineParser& p, const ModelOptions& o) {
  models::BackendConfig c;
  const bool kindSet = p.isSet(name(o, "backend"));
  const bool replaySet = p.isSet(name(o, "replay"));
  c.kind = kindSet ? value(p, o, "backend") : replaySet ? "replay" : o.defaultKind.empty() ? "offline" : o.defaultKind;
  if (replaySet && c.kind != "replay")
    return makeError("--" + o.prefix + "replay goes with --" + o.prefix + "backend replay only");
  if (c.kind == "replay" && !replaySet)
    return makeError("--" + o.prefix + "backend replay needs --" + o.prefix + "replay FILE");
  c.baseUrl = value(p, o, "base-url");
  c.model = value(p, o, "model");
  c.replayPath = value(p, o, "replay");
  if (o.record) c.recordPath = value(p, o, "record");
  auto timeout = number(p, "timeout", 0.1, 86400);
  if (!timeout) return Error{timeout.error()};
  c.timeoutS = *timeout;
  if (o.attempts) {
    auto attempts = number(p, "attempts", 1, 20);
    if (!attempts) return Error{attempts.error()};
    c.maxAttempts = static_cast<int>(*attempts);
  }
  if (o.structured) {
    auto structured = models::structuredOutputFromName(opt(p, "structured"));
    if (!structured) return Error{structured.error()};
    c.structured = *structured;
  }
  if (o.stream && p.isSet("stream")) {
    c.stream = true;
    c.onText = [](const std::string& text) { std::fputs(text.c_str(), stderr); };
  }
  return c;
}

}  // namespace gw::app
