// Operator keys: a trusted public key file (operators/NAME.pub, hex) through trustedKeys, which
// execute's signature check reads, and a signature made of the input's hex checked against each
// key; and the same bytes as the operator's private key file (PEM, mode 0600) through
// signMessage, whose signature must verify with the key it names.
#include "fuzz_support.h"
#include "robot/operator_keys.h"

#include <sys/stat.h>

#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = [] {
    const std::string d = gw::fuzz::scratchPath("operators");
    std::filesystem::create_directories(d);
    return d;
  }();
  static const std::string pub = dir + "/alice.pub";
  static const std::string pem = gw::fuzz::scratchPath("ed25519.pem");
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  gw::fuzz::writeText(pub, bytes);
  for (const auto& key : gw::robot::trustedKeys(dir)) {
    const std::string value = key.publicKeyHex + key.publicKeyHex;
    (void)gw::robot::verifySignature({key.publicKeyHex, value}, bytes);
  }
  (void)gw::robot::verifySignature({bytes.substr(0, 64), bytes.size() > 64 ? bytes.substr(64) : ""}, "message");
  gw::fuzz::writeText(pem, bytes);
  ::chmod(pem.c_str(), 0600);
  auto signature = gw::robot::signMessage(pem, "approval text");
  if (signature && !gw::robot::verifySignature(*signature, "approval text")) __builtin_trap();
  return 0;
}
