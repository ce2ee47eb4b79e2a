// What `approve` binds and `execute` checks besides the plan: the arm named on the command line
// as one text, the verifier settings as one hash, and where operator keys live (the ledger of used
// approvals is the user's, robot/approval_ledger.h: no option names it).
#pragma once

#include "core/result.h"
#include "plan/verifier.h"

#include <QCommandLineParser>

#include <string>

namespace gw::app {

// "panda", "none" or "urdf:SHA256:BASE:TIP" for --arm, --base-link, --tip-link.
Result<std::string> armBinding(const QCommandLineParser& parser);

// SHA-256 of the effective verifier settings (file and --home).
std::string settingsBinding(const plan::VerifierSettings& settings);

// Adds --config-dir (operator keys; default $XDG_CONFIG_HOME/groundwork).
void addConfigDirOption(QCommandLineParser& parser);
std::string configDir(const QCommandLineParser& parser);

}  // namespace gw::app
