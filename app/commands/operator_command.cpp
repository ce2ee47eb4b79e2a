// `groundwork operator init`: creates the operator's Ed25519 signing key. The private key goes to
// CONFIG/operator/ed25519.pem (mode 0600), the public key to CONFIG/operators/NAME.pub, the folder
// of trusted keys that `execute` and the workbench check approvals against (once one exists, an
// unsigned approval is refused unless --allow-unsigned); copy that file to the machine that
// executes to trust this operator there. The key signs only for NAME.
#include "commands/approval_inputs.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "robot/operator_keys.h"

#include <QCommandLineParser>

#include <cstdio>
#include <string>

namespace gw::app {

int runOperator(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "init")
    return usage("expected: operator init --name NAME");
  QCommandLineParser p;
  p.addOption({"name", "The operator's name (letters, digits, - _ .), as given to approve --operator.", "NAME"});
  addConfigDirOption(p);
  if (auto code = parseOrExit(p, argumentsOf(argc - 1, argv + 1),
                              "Operator signing keys: 'operator init --name NAME' creates an Ed25519 "
                              "key pair that approve signs with."))
    return *code;
  if (!p.isSet("name")) return usage("--name is required");
  const std::string dir = configDir(p);
  const std::string name = opt(p, "name");
  auto key = robot::createOperatorKey(dir, name);
  if (!key) return fail(key.error());
  const auto files = robot::operatorKeyFiles(dir, name);
  std::printf("created the signing key of %s\n  private: %s (mode 0600)\n  public:  %s (%s)\n", name.c_str(),
              files.privateKey.c_str(), files.publicKey.c_str(), key->c_str());
  return 0;
}

}  // namespace gw::app
