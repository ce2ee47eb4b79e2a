#include "commands/approval_inputs.h"
#include "commands/options.h"

#include "robot/approval.h"
#include "robot/operator_keys.h"

namespace gw::app {

Result<std::string> armBinding(const QCommandLineParser& parser) {
  const std::string arm = opt(parser, "arm");
  if (arm.empty() || arm == "panda") return std::string("panda");
  if (arm == "none") return std::string("none");
  auto sha = robot::fileSha256(arm);
  if (!sha) return Error{sha.error()};
  return "urdf:" + *sha + ":" + opt(parser, "base-link") + ":" +
         opt(parser, "tip-link");
}

std::string settingsBinding(const plan::VerifierSettings& settings) {
  return robot::approvalSettingsSha256(plan::toJson(settings));
}

void addConfigDirOption(QCommandLineParser& parser) {
  parser.addOption({"config-dir",
                    "Folder of operator keys (operator/ed25519.pem, operators/*.pub); default "
                    "$XDG_CONFIG_HOME/groundwork or ~/.config/groundwork.",
                    "DIR"});
}

std::string configDir(const QCommandLineParser& parser) {
  return parser.isSet("config-dir") ? opt(parser, "config-dir") : robot::defaultConfigDir();
}

}  // namespace gw::app
