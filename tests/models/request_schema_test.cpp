// Every request body the OpenAI-compatible client sends conforms to CreateChatCompletionRequest
// of the published OpenAPI description (../shared/spec/openai-openapi.yaml), and the check itself
// refuses malformed bodies, so a client that sent one would fail here.
#include "core/files.h"
#include "models/json_schema.h"
#include "models/openai_backend.h"
#include "support/chat_fixtures.h"
#include "support/peers.h"
#include "support/scratch.h"
#include "support/scripted_server.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace request_schema_test {

using gw::test::ScriptedServer;
using nlohmann::json;

class RequestSchemaTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void client_requests_conform_to_the_openapi_schema_data();
  void client_requests_conform_to_the_openapi_schema();
  void the_check_refuses_malformed_requests_data();
  void the_check_refuses_malformed_requests();

 private:
  std::optional<gw::models::JsonSchema> schema_;
  std::string missing_;
};

void RequestSchemaTest::initTestCase() {
  missing_ = gw::test::missingPeer("js-yaml");
  if (!missing_.empty()) return;
  std::string error;
  const std::string path = gw::test::extractOpenApiSchema("CreateChatCompletionRequest", gw::test::scratchDir(), error);
  QVERIFY2(!path.empty(), error.c_str());
  auto schema = gw::models::JsonSchema::load(path);
  QVERIFY2(schema.ok(), schema.error().c_str());
  schema_ = schema.value();
}

void RequestSchemaTest::client_requests_conform_to_the_openapi_schema_data() {
  QTest::addColumn<QString>("mode");
  QTest::addColumn<bool>("stream");
  QTest::addColumn<bool>("image");
  QTest::addColumn<bool>("schema");
  QTest::addColumn<bool>("completionTokens");
  QTest::newRow("text only, free answer") << "auto" << false << false << false << false;
  QTest::newRow("image and json_schema") << "json_schema" << false << true << true << false;
  QTest::newRow("image and json_object") << "json_object" << false << true << true << false;
  QTest::newRow("image and instruction") << "instruction" << false << true << true << false;
  QTest::newRow("streaming with usage") << "json_schema" << true << true << true << false;
  QTest::newRow("max_completion_tokens") << "json_schema" << false << true << true << true;
}

void RequestSchemaTest::client_requests_conform_to_the_openapi_schema() {
  GW_REQUIRE_PEER(missing_);
  QFETCH(QString, mode);
  QFETCH(bool, stream);
  QFETCH(bool, image);
  QFETCH(bool, schema);
  QFETCH(bool, completionTokens);
  ScriptedServer server;
  server.push(gw::test::jsonReply(200, gw::test::openAiCompletion(gw::test::validPlanJson())));
  gw::models::OpenAiOptions options;
  options.baseUrl = server.baseUrl() + "/v1";
  options.model = "gpt-4o";
  options.stream = stream;
  options.structured = gw::models::structuredOutputFromName(mode.toStdString()).value();
  options.maxCompletionTokens = completionTokens;
  options.imageDetail = image ? "high" : "";
  gw::models::ChatRequest request = gw::test::planRequest();
  if (!image) request.images.clear();
  if (!schema) request.responseSchema = nullptr;
  gw::models::OpenAiBackend backend(options);
  auto reply = backend.chat(request);
  QVERIFY2(reply.ok(), reply.error().c_str());
  const json sent = json::parse(server.requests().at(0).body);
  const auto problems = schema_->validate(sent);
  std::string all;
  for (const auto& p : problems) all += p + "\n";
  QVERIFY2(problems.empty(), all.c_str());
}

void RequestSchemaTest::the_check_refuses_malformed_requests_data() {
  QTest::addColumn<QString>("body");
  QTest::addColumn<QString>("problem");
  QTest::newRow("no messages") << R"({"model":"m"})" << "missing required property 'messages'";
  QTest::newRow("no model") << R"({"messages":[{"role":"user","content":"hi"}]})" << "missing required property 'model'";
  QTest::newRow("empty messages") << R"({"model":"m","messages":[]})" << "fewer than 1";
  QTest::newRow("unknown role") << R"({"model":"m","messages":[{"role":"robot","content":"hi"}]})" << "/messages/0";
  QTest::newRow("image part without url")
      << R"({"model":"m","messages":[{"role":"user","content":[{"type":"image_url","image_url":{}}]}]})" << "/messages/0";
  QTest::newRow("temperature as text") << R"({"model":"m","messages":[{"role":"user","content":"hi"}],"temperature":"hot"})"
                                       << "/temperature";
  QTest::newRow("unknown response format")
      << R"({"model":"m","messages":[{"role":"user","content":"hi"}],"response_format":{"type":"yaml"}})" << "/response_format";
  QTest::newRow("stream as text") << R"({"model":"m","messages":[{"role":"user","content":"hi"}],"stream":"yes"})" << "/stream";
}

void RequestSchemaTest::the_check_refuses_malformed_requests() {
  GW_REQUIRE_PEER(missing_);
  QFETCH(QString, body);
  QFETCH(QString, problem);
  const auto problems = schema_->validate(json::parse(body.toStdString()));
  QVERIFY(!problems.empty());
  QVERIFY2(problems.front().find(problem.toStdString()) != std::string::npos, problems.front().c_str());
}

GW_TEST_GUILESS_MAIN(RequestSchemaTest)

}  // namespace request_schema_test

#include "request_schema_test.moc"
