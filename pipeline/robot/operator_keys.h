// Operator signing keys (Ed25519, OpenSSL). `groundwork operator init` makes one key pair per
// operator: the private key in a file only the user can read, the public key in the folder of
// trusted operators' keys that `execute --require-signature` checks approvals against. Keys and
// signatures travel as hex text.
#pragma once

#include "core/result.h"

#include <string>
#include <vector>

namespace gw::robot {

// $XDG_CONFIG_HOME/groundwork, else ~/.config/groundwork.
std::string defaultConfigDir();

struct OperatorKeyFiles {
  std::string privateKey;  // CONFIG/operator/ed25519.pem, mode 0600 in a 0700 folder
  std::string publicKey;   // CONFIG/operators/NAME.pub: the name's trusted public key (hex)
};

OperatorKeyFiles operatorKeyFiles(const std::string& configDir, const std::string& name);

// Creates the key pair; refuses to overwrite an existing private key. Returns the public key (hex).
Result<std::string> createOperatorKey(const std::string& configDir, const std::string& name);

struct Signature {
  std::string publicKeyHex;  // 64 hex digits
  std::string valueHex;      // 128 hex digits
};

// Signs `message` with the private key in `privateKeyPath` (refused when others can read it).
Result<Signature> signMessage(const std::string& privateKeyPath, const std::string& message);

// True when `signature` is a valid Ed25519 signature of `message` by its public key.
bool verifySignature(const Signature& signature, const std::string& message);

struct TrustedKey {
  std::string name;          // the file's name without .pub
  std::string publicKeyHex;
};

// Every CONFIG/operators/*.pub (or `dir`'s *.pub); a file that is not one hex key is skipped.
std::vector<TrustedKey> trustedKeys(const std::string& dir);

}  // namespace gw::robot
