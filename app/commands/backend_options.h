// The model options of every command that calls a model (`ask`, `plan`, `eval`), in one place:
// --backend, --base-url, --model, --replay, --record for each model role (a prefix such as
// "supervisor-" names the second model's), and once per command the call limits --timeout,
// --attempts, --stream, --structured. One parser, one set of messages, one BackendConfig.
#pragma once

#include "core/result.h"
#include "models/backend_factory.h"

#include <QCommandLineParser>

#include <optional>
#include <string>

namespace gw::app {

struct ModelOptions {
  std::string prefix;           // "" for the planner (VLM), "supervisor-" for the SLM
  std::string role;             // "the VLM", "the supervisor", for help texts
  std::string kinds;            // the --backend help: the kinds this command takes
  std::string defaultKind;      // "" = no default: the option is unset unless given
  bool record = true;           // whether --PREFIXrecord is offered
  // Call limits (once per command, with the unprefixed role): --timeout always, these when set.
  bool attempts = false, stream = false, structured = false;
};

void addModelOptions(QCommandLineParser& parser, const ModelOptions& options);

// The supervisor model's options (--supervisor-backend, --supervisor-base-url, ...), the same for
// every command that runs the supervision loop (`plan`, `eval`).
ModelOptions supervisorModelOptions();

// The supervisor model the options name; none when --supervisor-backend is not given. The
// offline planner cannot supervise.
Result<std::optional<models::BackendConfig>> supervisorConfig(const QCommandLineParser& parser);

// The backend the options name. --PREFIXreplay alone implies --PREFIXbackend replay; replay
// without a file, a file with another kind, and numbers out of range are errors naming the option.
Result<models::BackendConfig> modelConfig(const QCommandLineParser& parser, const ModelOptions& options);

}  // namespace gw::app
