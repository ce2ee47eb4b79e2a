// The npm peers of the model-client tests (installed by scripts/install-test-peers.sh): the
// @dwmkerr/mock-llm server and the js-yaml package that extracts a schema from the OpenAPI file.
// A test that needs a missing peer fails under CI and is skipped elsewhere (support/under_ci.h).
#pragma once

#include <QProcess>
#include <QString>
#include <QtTest/QtTest>

#include "support/under_ci.h"

#include <memory>
#include <string>

namespace gw::test {

// build-peers/ in the source tree, or $GW_TEST_PEERS_DIR.
std::string peersDir();
std::string nodeExecutable();  // "" when node is not on PATH

// Why the peer `package` (e.g. "@dwmkerr/mock-llm") cannot be used, "" when it can.
std::string missingPeer(const std::string& package);

// Extracts components.schemas.<name> of ../shared/spec/openai-openapi.yaml into a self-contained
// JSON Schema file in `outDir`; returns its path, or "" with `error` set.
std::string extractOpenApiSchema(const std::string& name, const std::string& outDir, std::string& error);

// A running mock-llm server on a free 127.0.0.1 port with the given rule file.
class MockLlm {
 public:
  ~MockLlm();
  bool start(const std::string& configPath, std::string& error);
  std::string baseUrl() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::string output() const;

 private:
  std::unique_ptr<QProcess> process_;
  int port_ = 0;
};

int freeLoopbackPort();

}  // namespace gw::test

// Skips, or under CI fails, the current test when `why` is not empty.
#define GW_REQUIRE_PEER(why)                                                   \
  do {                                                                         \
    const std::string gwWhy = (why);                                           \
    if (!gwWhy.empty()) GW_SKIP_OR_FAIL_UNDER_CI("test peer missing: " + gwWhy); \
  } while (false)
