// The OpenAI-compatible client against a scripted local server: answers in every wrapping, bad
// answers classed, image parts and structured output in the request, streaming split at every
// byte, fallbacks, environment settings, and the API key kept out of everything but the header.
#include "core/encoding.h"
#include "models/openai_backend.h"
#include "support/chat_fixtures.h"
#include "support/scripted_server.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <cstdlib>

namespace openai_backend_test {

using gw::test::ScriptedReply;
using gw::test::ScriptedServer;
using gw::test::jsonReply;
using gw::test::openAiCompletion;
using gw::test::openAiStream;
using gw::test::sseReply;
using nlohmann::json;

namespace {

gw::models::OpenAiOptions optionsFor(const ScriptedServer& server) {
  gw::models::OpenAiOptions o;
  o.baseUrl = server.baseUrl() + "/v1";
  o.model = "test-vlm";
  o.http.totalTimeoutS = 5;
  o.http.sleep = [](double, const gw::models::CancelFlag*) { return true; };
  return o;
}

json sentBody(const ScriptedServer& server, std::size_t i = 0) { return json::parse(server.requests().at(i).body); }

}  // namespace

class OpenAiBackendTest : public QObject {
  Q_OBJECT

 private slots:
  void parses_the_answer_however_it_is_wrapped_data();
  void parses_the_answer_however_it_is_wrapped();
  void keeps_raw_and_classes_an_invalid_answer_data();
  void keeps_raw_and_classes_an_invalid_answer();
  void sends_the_image_as_a_data_url_and_the_schema_as_response_format();
  void falls_back_to_a_json_instruction_when_the_server_refuses_the_schema();
  void json_object_mode_asks_for_json_and_states_the_schema();
  void streams_events_split_at_every_byte_boundary();
  void streams_one_byte_per_network_write();
  void reports_an_error_event_inside_the_stream();
  void reports_a_stream_that_ends_before_it_is_complete();
  void understands_a_plain_reply_to_a_streaming_request();
  void explains_an_answer_cut_off_at_the_token_limit();
  void retries_500_then_answers();
  void reports_http_errors_without_the_key();
  void keeps_the_key_out_of_request_and_raw_even_when_echoed();
  void takes_base_url_and_key_from_the_environment();
  void reports_a_reply_that_is_not_a_chat_completion();
};

void OpenAiBackendTest::parses_the_answer_however_it_is_wrapped_data() {
  QTest::addColumn<QString>("content");
  const QString plan = QString::fromStdString(gw::test::validPlanJson());
  QTest::newRow("valid JSON") << plan;
  QTest::newRow("fenced JSON") << "```json\n" + plan + "\n```";
  QTest::newRow("prose around JSON") << "Here is my plan.\n" + plan + "\nLet me know if it works.";
}

void OpenAiBackendTest::parses_the_answer_however_it_is_wrapped() {
  QFETCH(QString, content);
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(content.toStdString(), 321, 54)));
  gw::models::OpenAiBackend backend(optionsFor(server));
  auto reply = backend.chat(gw::test::planRequest());
  QVERIFY2(reply.ok(), reply.error().c_str());
  QVERIFY2(reply->answerValid(), reply->answerError.c_str());
  QCOMPARE(reply->raw, content.toStdString());
  QCOMPARE(reply->parsed["task_steps"][1]["action"].get<std::string>(), std::string("grasp('mug')"));
  QCOMPARE(reply->usage.promptTokens, 321);
  QCOMPARE(reply->usage.completionTokens, 54);
  QCOMPARE(reply->backend, std::string("openai"));
  QCOMPARE(reply->model, std::string("test-vlm"));
  QVERIFY(reply->latencyMs > 0);
  QCOMPARE(reply->request, sentBody(server));
}

void OpenAiBackendTest::keeps_raw_and_classes_an_invalid_answer_data() {
  QTest::addColumn<QString>("content");
  QTest::addColumn<QString>("error");
  QTest::newRow("invalid JSON") << R"({"scene_description": {"objects": [}, "task_steps": )" << "unparsable answer:";
  QTest::newRow("no JSON at all") << "I am sorry, I cannot see an image." << "unparsable answer:";
  QTest::newRow("schema violation: missing steps") << R"({"scene_description": {"objects": []}})"
                                                   << "missing required property 'task_steps'";
  QTest::newRow("schema violation: bad position") << R"({"scene_description": {"objects": [{"name": "mug", "position": [1, 2]}]}, "task_steps": []})"
                                                  << "at /scene_description/objects/0/position: has 2 items";
}

void OpenAiBackendTest::keeps_raw_and_classes_an_invalid_answer() {
  QFETCH(QString, content);
  QFETCH(QString, error);
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(content.toStdString())));
  gw::models::OpenAiBackend backend(optionsFor(server));
  auto reply = backend.chat(gw::test::planRequest());
  QVERIFY2(reply.ok(), reply.error().c_str());
  QVERIFY(!reply->answerValid());
  QVERIFY2(reply->answerError.find(error.toStdString()) != std::string::npos, reply->answerError.c_str());
  QCOMPARE(reply->raw, content.toStdString());
}

void OpenAiBackendTest::sends_the_image_as_a_data_url_and_the_schema_as_response_format() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  gw::models::OpenAiBackend backend(optionsFor(server));
  QVERIFY(backend.chat(gw::test::planRequest()).ok());
  const json body = sentBody(server);
  QCOMPARE(server.requests().at(0).path, std::string("/v1/chat/completions"));
  QCOMPARE(body["model"].get<std::string>(), std::string("test-vlm"));
  QCOMPARE(body["messages"][0]["role"].get<std::string>(), std::string("system"));
  const json& parts = body["messages"][1]["content"];
  QCOMPARE(parts[0]["type"].get<std::string>(), std::string("text"));
  QCOMPARE(parts[1]["type"].get<std::string>(), std::string("image_url"));
  const std::string url = parts[1]["image_url"]["url"].get<std::string>();
  QCOMPARE(url, "data:image/png;base64," + gw::base64Encode(gw::test::tinyPng()));
  QCOMPARE(body["response_format"]["type"].get<std::string>(), std::string("json_schema"));
  QCOMPARE(body["response_format"]["json_schema"]["name"].get<std::string>(), std::string("vlm_direct"));
  QVERIFY(body["response_format"]["json_schema"]["schema"].contains("properties"));
  QVERIFY(body["response_format"]["json_schema"]["schema"].dump().find("x-aliases") == std::string::npos);
  QCOMPARE(body["max_tokens"].get<int>(), 512);
  QVERIFY(!body.contains("stream"));
}

void OpenAiBackendTest::falls_back_to_a_json_instruction_when_the_server_refuses_the_schema() {
  ScriptedServer server;
  server.push(jsonReply(400, R"({"error":{"message":"response_format json_schema is not supported by this model"}})"));
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  gw::models::OpenAiBackend backend(optionsFor(server));
  auto reply = backend.chat(gw::test::planRequest());
  QVERIFY2(reply.ok(), reply.error().c_str());
  QVERIFY(reply->answerValid());
  QCOMPARE(backend.structuredMode(), gw::models::StructuredOutput::Instruction);
  const json retried = sentBody(server, 1);
  QVERIFY(!retried.contains("response_format"));
  QVERIFY(retried["messages"][0]["content"].get<std::string>().find("JSON Schema") != std::string::npos);
  QCOMPARE(reply->request, retried);
  QVERIFY(backend.chat(gw::test::planRequest()).ok());  // remembered: no second refusal needed
  QVERIFY(!sentBody(server, 2).contains("response_format"));
  QCOMPARE(server.requestCount(), std::size_t(3));
}

void OpenAiBackendTest::json_object_mode_asks_for_json_and_states_the_schema() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  auto options = optionsFor(server);
  options.structured = gw::models::StructuredOutput::JsonObject;
  gw::models::OpenAiBackend backend(options);
  QVERIFY(backend.chat(gw::test::planRequest()).ok());
  const json body = sentBody(server);
  QCOMPARE(body["response_format"], json({{"type", "json_object"}}));
  QVERIFY(body["messages"][0]["content"].get<std::string>().find("\"task_steps\"") != std::string::npos);
}

void OpenAiBackendTest::streams_events_split_at_every_byte_boundary() {
  const std::string plan = gw::test::validPlanJson();
  const std::string stream = openAiStream({plan.substr(0, 17), plan.substr(17, 40), plan.substr(57)}, 99, 33);
  ScriptedServer server;
  for (std::size_t cut = 1; cut < stream.size(); ++cut) server.push(sseReply(stream, {cut}));
  auto options = optionsFor(server);
  options.stream = true;
  std::string streamed;
  options.onText = [&](const std::string& text) { streamed += text; };
  gw::models::OpenAiBackend backend(options);
  for (std::size_t cut = 1; cut < stream.size(); ++cut) {
    streamed.clear();
    auto reply = backend.chat(gw::test::planRequest());
    QVERIFY2(reply.ok(), (std::to_string(cut) + ": " + reply.error()).c_str());
    QVERIFY2(reply->answerValid(), reply->answerError.c_str());
    QCOMPARE(reply->raw, plan);
    QCOMPARE(streamed, plan);
    QCOMPARE(reply->usage.completionTokens, 33);
  }
  const json body = sentBody(server);
  QCOMPARE(body["stream"].get<bool>(), true);
  QCOMPARE(body["stream_options"]["include_usage"].get<bool>(), true);
}

void OpenAiBackendTest::streams_one_byte_per_network_write() {
  const std::string plan = gw::test::validPlanJson();
  const std::string stream = openAiStream({plan});
  std::vector<std::size_t> cuts;
  for (std::size_t i = 1; i < stream.size(); ++i) cuts.push_back(i);
  ScriptedServer server;
  ScriptedReply reply = sseReply(stream, cuts);
  reply.pauseMs = 0;
  server.push(reply);
  auto options = optionsFor(server);
  options.stream = true;
  gw::models::OpenAiBackend backend(options);
  auto r = backend.chat(gw::test::planRequest());
  QVERIFY2(r.ok(), r.error().c_str());
  QCOMPARE(r->raw, plan);
}

void OpenAiBackendTest::reports_an_error_event_inside_the_stream() {
  ScriptedServer server;
  server.push(sseReply("data: {\"choices\":[{\"delta\":{\"content\":\"{\"}}]}\n\n"
                       "data: {\"error\":{\"message\":\"the model crashed\"}}\n\n"));
  auto options = optionsFor(server);
  options.stream = true;
  gw::models::OpenAiBackend backend(options);
  auto r = backend.chat(gw::test::planRequest());
  QVERIFY(!r.ok());
  QVERIFY2(r.error().find("the model crashed") != std::string::npos, r.error().c_str());
}

void OpenAiBackendTest::reports_a_stream_that_ends_before_it_is_complete() {
  ScriptedServer server;
  server.push(sseReply("data: {\"choices\":[{\"delta\":{\"content\":\"{\\\"scene\"}}]}\n\n"));
  auto options = optionsFor(server);
  options.stream = true;
  gw::models::OpenAiBackend backend(options);
  auto r = backend.chat(gw::test::planRequest());
  QVERIFY(!r.ok());
  QVERIFY2(r.error().find("ended before the answer was complete") != std::string::npos, r.error().c_str());
}

void OpenAiBackendTest::understands_a_plain_reply_to_a_streaming_request() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  auto options = optionsFor(server);
  options.stream = true;
  gw::models::OpenAiBackend backend(options);
  auto r = backend.chat(gw::test::planRequest());
  QVERIFY2(r.ok(), r.error().c_str());
  QVERIFY(r->answerValid());
}

void OpenAiBackendTest::explains_an_answer_cut_off_at_the_token_limit() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(R"({"scene_description": {"objects": [{"na)", 10, 512, "length")));
  gw::models::OpenAiBackend backend(optionsFor(server));
  auto r = backend.chat(gw::test::planRequest());
  QVERIFY(r.ok());
  QVERIFY2(r->answerError.find("cut off at the token limit of 512") != std::string::npos, r->answerError.c_str());
}

void OpenAiBackendTest::retries_500_then_answers() {
  ScriptedServer server;
  server.push(jsonReply(500, R"({"error":{"message":"busy"}})"));
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  gw::models::OpenAiBackend backend(optionsFor(server));
  auto r = backend.chat(gw::test::planRequest());
  QVERIFY2(r.ok(), r.error().c_str());
  QVERIFY(r->answerValid());
  QCOMPARE(server.requestCount(), std::size_t(2));
}

void OpenAiBackendTest::reports_http_errors_without_the_key() {
  const std::string key = "sk-proj-SECRET-abcdefghijklmnop";
  ScriptedServer server;
  server.push(jsonReply(401, R"({"error":{"message":"Incorrect API key provided: )" + key + R"(."}})"));
  auto options = optionsFor(server);
  options.apiKey = key;
  gw::models::OpenAiBackend backend(options);
  auto r = backend.chat(gw::test::planRequest());
  QVERIFY(!r.ok());
  QVERIFY2(r.error().rfind("HTTP 401 from " + server.baseUrl(), 0) == 0, r.error().c_str());
  QVERIFY(r.error().find(key) == std::string::npos);
  QCOMPARE(server.requestCount(), std::size_t(1));
}

void OpenAiBackendTest::keeps_the_key_out_of_request_and_raw_even_when_echoed() {
  const std::string key = "sk-proj-ECHO-0123456789";
  ScriptedServer server;
  const std::string echoed = R"({"scene_description":{"objects":[]},"task_steps":[],"note":")" + key + "\"}";
  server.push(jsonReply(200, openAiCompletion(echoed)));
  auto options = optionsFor(server);
  options.apiKey = key;
  gw::models::OpenAiBackend backend(options);
  auto r = backend.chat(gw::test::planRequest());
  QVERIFY2(r.ok(), r.error().c_str());
  QCOMPARE(server.requests().at(0).headers.at("authorization"), "Bearer " + key);
  QVERIFY(server.requests().at(0).body.find(key) == std::string::npos);
  QVERIFY(r->request.dump().find(key) == std::string::npos);
  QVERIFY(r->raw.find(key) == std::string::npos);
  QVERIFY(r->parsed.dump().find(key) == std::string::npos);
}

void OpenAiBackendTest::takes_base_url_and_key_from_the_environment() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  qputenv("OPENAI_BASE_URL", QByteArray::fromStdString(server.baseUrl() + "/v1/"));
  qputenv("OPENAI_API_KEY", "sk-from-environment");
  gw::models::OpenAiOptions options;
  options.model = "env-model";
  options = gw::models::withOpenAiEnvironment(options);
  qunsetenv("OPENAI_BASE_URL");
  qunsetenv("OPENAI_API_KEY");
  gw::models::OpenAiBackend backend(options);
  QVERIFY(backend.chat(gw::test::planRequest()).ok());
  QCOMPARE(server.requests().at(0).path, std::string("/v1/chat/completions"));
  QCOMPARE(server.requests().at(0).headers.at("authorization"), std::string("Bearer sk-from-environment"));
  QCOMPARE(gw::models::withOpenAiEnvironment({}).baseUrl, std::string("https://api.openai.com/v1"));
}

void OpenAiBackendTest::reports_a_reply_that_is_not_a_chat_completion() {
  ScriptedServer server;
  server.push(jsonReply(200, "<html>proxy login</html>", {{"Content-Type", "text/html"}}));
  server.push(jsonReply(200, R"({"choices":[]})"));
  gw::models::OpenAiBackend backend(optionsFor(server));
  auto html = backend.chat(gw::test::planRequest());
  QVERIFY(!html.ok());
  QVERIFY2(html.error().find("did not answer with a chat completion") != std::string::npos, html.error().c_str());
  QVERIFY(html.error().find("proxy login") != std::string::npos);
  auto empty = backend.chat(gw::test::planRequest());
  QVERIFY(!empty.ok());
  QVERIFY(empty.error().find("no choices") != std::string::npos);
}

GW_TEST_GUILESS_MAIN(OpenAiBackendTest)

}  // namespace openai_backend_test

#include "openai_backend_test.moc"
