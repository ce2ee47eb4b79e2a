// The Ollama native client against a scripted local server: the /api/chat body (raw base64
// images, the schema in "format"), plain and line-delimited streamed replies cut at every byte,
// and Ollama's own error replies.
#include "core/encoding.h"
#include "models/ollama_backend.h"
#include "support/chat_fixtures.h"
#include "support/scripted_server.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace ollama_backend_test {

using gw::test::ScriptedReply;
using gw::test::ScriptedServer;
using gw::test::jsonReply;
using gw::test::ollamaChat;
using gw::test::ollamaStream;
using nlohmann::json;

namespace {

gw::models::OllamaOptions optionsFor(const ScriptedServer& server) {
  gw::models::OllamaOptions o;
  o.baseUrl = server.baseUrl();
  o.model = "llava:13b";
  o.http.totalTimeoutS = 5;
  o.http.sleep = [](double, const gw::models::CancelFlag*) { return true; };
  return o;
}

ScriptedReply ndjson(const std::string& body, std::vector<std::size_t> splits = {}) {
  ScriptedReply r;
  r.headers = {{"Content-Type", "application/x-ndjson"}};
  r.body = body;
  r.splits = std::move(splits);
  return r;
}

}  // namespace

class OllamaBackendTest : public QObject {
  Q_OBJECT

 private slots:
  void sends_images_as_raw_base64_and_the_schema_as_format();
  void parses_a_plain_reply_with_token_counts();
  void streams_lines_split_at_every_byte_boundary();
  void reports_a_missing_model();
  void reports_an_error_line_in_the_stream();
  void reports_a_stream_without_its_final_line();
  void without_schema_format_asks_for_json_and_states_the_schema();
  void takes_the_host_from_ollama_host();
};

void OllamaBackendTest::sends_images_as_raw_base64_and_the_schema_as_format() {
  ScriptedServer server;
  server.push(jsonReply(200, ollamaChat(gw::test::validPlanJson())));
  gw::models::OllamaBackend backend(optionsFor(server));
  auto reply = backend.chat(gw::test::planRequest());
  QVERIFY2(reply.ok(), reply.error().c_str());
  const auto req = server.requests().at(0);
  QCOMPARE(req.path, std::string("/api/chat"));
  const json body = json::parse(req.body);
  QCOMPARE(body["model"].get<std::string>(), std::string("llava:13b"));
  QCOMPARE(body["stream"].get<bool>(), false);
  QCOMPARE(body["messages"][0]["role"].get<std::string>(), std::string("system"));
  QCOMPARE(body["messages"][1]["images"][0].get<std::string>(), gw::base64Encode(gw::test::tinyPng()));
  QVERIFY(body["messages"][1]["content"].get<std::string>().find("pick up the mug") != std::string::npos);
  QCOMPARE(body["format"]["required"], json({"scene_description", "task_steps"}));
  QVERIFY(body["format"].dump().find("x-aliases") == std::string::npos);
  QCOMPARE(body["options"]["num_predict"].get<int>(), 512);
  QCOMPARE(reply->request, body);
}

void OllamaBackendTest::parses_a_plain_reply_with_token_counts() {
  ScriptedServer server;
  server.push(jsonReply(200, ollamaChat("```json\n" + gw::test::validPlanJson() + "\n```", 640, 88)));
  gw::models::OllamaBackend backend(optionsFor(server));
  auto reply = backend.chat(gw::test::planRequest());
  QVERIFY2(reply.ok(), reply.error().c_str());
  QVERIFY2(reply->answerValid(), reply->answerError.c_str());
  QCOMPARE(reply->backend, std::string("ollama"));
  QCOMPARE(reply->model, std::string("test-llava"));
  QCOMPARE(reply->usage.promptTokens, 640);
  QCOMPARE(reply->usage.completionTokens, 88);
  QCOMPARE(reply->parsed["task_steps"].size(), std::size_t(2));
}

void OllamaBackendTest::streams_lines_split_at_every_byte_boundary() {
  const std::string plan = gw::test::validPlanJson();
  const std::string stream = ollamaStream({plan.substr(0, 30), plan.substr(30, 50), plan.substr(80)});
  ScriptedServer server;
  for (std::size_t cut = 1; cut < stream.size(); ++cut) server.push(ndjson(stream, {cut}));
  auto options = optionsFor(server);
  options.stream = true;
  gw::models::OllamaBackend backend(options);
  for (std::size_t cut = 1; cut < stream.size(); ++cut) {
    auto reply = backend.chat(gw::test::planRequest());
    QVERIFY2(reply.ok(), (std::to_string(cut) + ": " + reply.error()).c_str());
    QCOMPARE(reply->raw, plan);
    QCOMPARE(reply->usage.completionTokens, 5);
  }
  QCOMPARE(json::parse(server.requests().at(0).body)["stream"].get<bool>(), true);
}

void OllamaBackendTest::reports_a_missing_model() {
  ScriptedServer server;
  server.push(jsonReply(404, R"({"error":"model \"llava:13b\" not found, try pulling it first"})"));
  gw::models::OllamaBackend backend(optionsFor(server));
  auto reply = backend.chat(gw::test::planRequest());
  QVERIFY(!reply.ok());
  QVERIFY2(reply.error().find("HTTP 404") != std::string::npos, reply.error().c_str());
  QVERIFY(reply.error().find("try pulling it first") != std::string::npos);
}

void OllamaBackendTest::reports_an_error_line_in_the_stream() {
  ScriptedServer server;
  server.push(ndjson(R"({"message":{"content":"{"},"done":false})" "\n" R"({"error":"out of memory"})" "\n"));
  auto options = optionsFor(server);
  options.stream = true;
  gw::models::OllamaBackend backend(options);
  auto reply = backend.chat(gw::test::planRequest());
  QVERIFY(!reply.ok());
  QVERIFY2(reply.error().find("out of memory") != std::string::npos, reply.error().c_str());
}

void OllamaBackendTest::reports_a_stream_without_its_final_line() {
  ScriptedServer server;
  server.push(ndjson(R"({"message":{"content":"{\"scene"},"done":false})" "\n"));
  auto options = optionsFor(server);
  options.stream = true;
  gw::models::OllamaBackend backend(options);
  auto reply = backend.chat(gw::test::planRequest());
  QVERIFY(!reply.ok());
  QVERIFY2(reply.error().find("ended before the answer was complete") != std::string::npos, reply.error().c_str());
}

void OllamaBackendTest::without_schema_format_asks_for_json_and_states_the_schema() {
  ScriptedServer server;
  server.push(jsonReply(200, ollamaChat(gw::test::validPlanJson())));
  auto options = optionsFor(server);
  options.schemaFormat = false;
  gw::models::OllamaBackend backend(options);
  QVERIFY(backend.chat(gw::test::planRequest()).ok());
  const json body = json::parse(server.requests().at(0).body);
  QCOMPARE(body["format"].get<std::string>(), std::string("json"));
  QVERIFY(body["messages"][0]["content"].get<std::string>().find("JSON Schema") != std::string::npos);
}

void OllamaBackendTest::takes_the_host_from_ollama_host() {
  qputenv("OLLAMA_HOST", "0.0.0.0:11500");
  QCOMPARE(gw::models::withOllamaEnvironment({}).baseUrl, std::string("http://127.0.0.1:11500"));
  qputenv("OLLAMA_HOST", "https://ollama.example:443");
  QCOMPARE(gw::models::withOllamaEnvironment({}).baseUrl, std::string("https://ollama.example:443"));
  qunsetenv("OLLAMA_HOST");
  QCOMPARE(gw::models::withOllamaEnvironment({}).baseUrl, std::string("http://127.0.0.1:11434"));
}

GW_TEST_GUILESS_MAIN(OllamaBackendTest)

}  // namespace ollama_backend_test

#include "ollama_backend_test.moc"
