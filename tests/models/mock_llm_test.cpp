// The OpenAI-compatible client against an independent third-party peer, the npm mock server
// @dwmkerr/mock-llm (installed by scripts/install-test-peers.sh): its rule files script the
// answers, its SSE streaming and its error injection, with request matching done by its own
// JMESPath rules, so the client is checked against an implementation that is not ours.
#include "core/files.h"
#include "models/openai_backend.h"
#include "support/chat_fixtures.h"
#include "support/peers.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <filesystem>

namespace mock_llm_test {

using nlohmann::json;

namespace {

const std::string kKey = "sk-mock-llm-0123456789abcdef";

std::string completion(const std::string& content) {
  return json({{"id", "chatcmpl-mock"},
               {"object", "chat.completion"},
               {"created", 1700000000},
               {"model", "{{jmes request body.model}}"},
               {"choices", {{{"index", 0}, {"message", {{"role", "assistant"}, {"content", content}}}, {"finish_reason", "stop"}}}}})
      .dump();
}

json rule(const std::string& tag, int status, const std::string& content, int sequence = -1) {
  json r = {{"path", "/v1/chat/completions"},
            {"method", "POST"},
            {"match", "contains(to_string(body.messages[-1].content), '" + tag + "')"},
            {"response", {{"status", status}, {"content", content}}}};
  if (sequence >= 0) r["sequence"] = sequence;
  return r;
}

// JSON is YAML, so the rule file is written with nlohmann and every string is escaped right.
json rules() {
  const std::string plan = gw::test::validPlanJson();
  const std::string error401 = R"({"error":{"message":"Incorrect API key provided.","type":"invalid_request_error","code":"invalid_api_key"}})";
  json list = json::array();
  list.push_back({{"path", "/v1/chat/completions"}, {"match", "@"},
                  {"response", {{"status", 400}, {"content", R"({"error":{"message":"no rule for this request"}})"}}}});
  list.push_back(rule("case:plan", 200, completion(plan)));
  list.push_back(rule("case:fenced", 200, completion("Sure, here it is:\n```json\n" + plan + "\n```")));
  list.push_back(rule("case:unauthorized", 401, error401));
  list.push_back(rule("case:echo-key", 200, completion("{{jmes request headers.authorization}}")));
  list.push_back(rule("case:flaky", 500, R"({"error":{"message":"injected failure"}})", 0));
  list.push_back(rule("case:flaky", 200, completion(plan), 1));
  json shape = rule("case:shape", 200, completion(plan));
  shape["match"] = "contains(to_string(body.messages[-1].content), 'case:shape') && body.messages[-1].content[1].type == 'image_url'"
                   " && starts_with(body.messages[-1].content[1].image_url.url, 'data:image/png;base64,')"
                   " && body.response_format.type == 'json_schema' && body.messages[0].role == 'system'";
  list.push_back(shape);
  return {{"streaming", {{"chunkSize", 7}, {"chunkIntervalMs", 1}}}, {"rules", list}};
}

gw::models::ChatRequest tagged(const std::string& tag) {
  gw::models::ChatRequest r = gw::test::planRequest();
  r.user += "\n" + tag;
  return r;
}

}  // namespace

class MockLlmTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void answers_a_plan_in_plain_and_fenced_form_data();
  void answers_a_plan_in_plain_and_fenced_form();
  void the_peer_recognises_the_request_shape();
  void streams_the_answer_in_small_chunks();
  void retries_an_injected_500();
  void reports_an_injected_401_plain_and_streamed();
  void keeps_the_key_out_of_the_answer_the_peer_echoes();

 private:
  gw::models::OpenAiBackend backend(bool stream = false) const {
    gw::models::OpenAiOptions o;
    o.baseUrl = mock_ ? mock_->baseUrl() : "";
    o.model = "mock-vlm";
    o.apiKey = kKey;
    o.stream = stream;
    o.http.totalTimeoutS = 20;
    o.http.sleep = [](double, const gw::models::CancelFlag*) { return true; };
    return gw::models::OpenAiBackend(o);
  }
  std::unique_ptr<gw::test::MockLlm> mock_;
  std::string missing_;
};

void MockLlmTest::initTestCase() {
  missing_ = gw::test::missingPeer("@dwmkerr/mock-llm");
  if (!missing_.empty()) return;
  std::filesystem::create_directories(gw::test::scratchDir());
  const std::string config = std::string(gw::test::scratchDir()) + "/mock-llm.yaml";
  QVERIFY(gw::writeFile(config, rules().dump(2)).ok());
  mock_ = std::make_unique<gw::test::MockLlm>();
  std::string error;
  if (!mock_->start(config, error)) {
    missing_ = error;
    mock_.reset();
  }
}

void MockLlmTest::answers_a_plan_in_plain_and_fenced_form_data() {
  QTest::addColumn<QString>("tag");
  QTest::newRow("plain") << "case:plan";
  QTest::newRow("fenced in prose") << "case:fenced";
}

void MockLlmTest::answers_a_plan_in_plain_and_fenced_form() {
  GW_REQUIRE_PEER(missing_);
  QFETCH(QString, tag);
  auto reply = backend().chat(tagged(tag.toStdString()));
  QVERIFY2(reply.ok(), reply.error().c_str());
  QVERIFY2(reply->answerValid(), reply->answerError.c_str());
  QCOMPARE(reply->model, std::string("mock-vlm"));
  QCOMPARE(reply->parsed["task_steps"][0]["action"].get<std::string>(), std::string("move_to([0.412, 0.120, 0.130])"));
}

void MockLlmTest::the_peer_recognises_the_request_shape() {
  GW_REQUIRE_PEER(missing_);
  auto reply = backend().chat(tagged("case:shape"));
  QVERIFY2(reply.ok(), reply.error().c_str());  // the catch-all rule answers 400 to any other shape
  QVERIFY(reply->answerValid());
}

void MockLlmTest::streams_the_answer_in_small_chunks() {
  GW_REQUIRE_PEER(missing_);
  int pieces = 0;
  std::string text;
  gw::models::OpenAiOptions o;
  o.baseUrl = mock_->baseUrl();
  o.model = "mock-vlm";
  o.stream = true;
  o.onText = [&](const std::string& piece) {
    ++pieces;
    text += piece;
  };
  gw::models::OpenAiBackend withCallback(o);
  auto reply = withCallback.chat(tagged("case:plan"));
  QVERIFY2(reply.ok(), reply.error().c_str());
  QVERIFY2(reply->answerValid(), reply->answerError.c_str());
  QCOMPARE(reply->raw, gw::test::validPlanJson());
  QCOMPARE(text, reply->raw);
  QVERIFY(pieces >= static_cast<int>(reply->raw.size() / 7));
}

void MockLlmTest::retries_an_injected_500() {
  GW_REQUIRE_PEER(missing_);
  auto reply = backend().chat(tagged("case:flaky"));
  QVERIFY2(reply.ok(), reply.error().c_str());
  QVERIFY(reply->answerValid());
}

void MockLlmTest::reports_an_injected_401_plain_and_streamed() {
  GW_REQUIRE_PEER(missing_);
  auto plain = backend().chat(tagged("case:unauthorized"));
  QVERIFY(!plain.ok());
  QVERIFY2(plain.error().find("HTTP 401") != std::string::npos, plain.error().c_str());
  QVERIFY(plain.error().find("Incorrect API key provided.") != std::string::npos);
  auto streamed = backend(true).chat(tagged("case:unauthorized"));
  QVERIFY(!streamed.ok());
  QVERIFY2(streamed.error().find("Incorrect API key provided.") != std::string::npos, streamed.error().c_str());
}

void MockLlmTest::keeps_the_key_out_of_the_answer_the_peer_echoes() {
  GW_REQUIRE_PEER(missing_);
  gw::models::ChatRequest request = tagged("case:echo-key");
  request.responseSchema = nullptr;
  auto reply = backend().chat(request);
  QVERIFY2(reply.ok(), reply.error().c_str());
  QCOMPARE(reply->raw, std::string("Bearer [redacted]"));
  QVERIFY(reply->request.dump().find(kKey) == std::string::npos);
}

GW_TEST_GUILESS_MAIN(MockLlmTest)

}  // namespace mock_llm_test

#include "mock_llm_test.moc"
