// Every field of every reply type a model server sends, given each wrong type, through both
// backends over a real local HTTP server: each ends in an error that names the field, never an
// exception. Beside it, the other ways a reply's content must not end or leak anything: the API
// key split over streamed events, a key cut by the excerpt of an error body, timeouts of 1e7 and
// inf, NaN or negative timeouts, and a Retry-After that is garbage.
#include "models/http_client.h"
#include "models/ollama_backend.h"
#include "models/openai_backend.h"
#include "support/chat_fixtures.h"
#include "support/scripted_server.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <cmath>
#include <limits>

namespace wrong_typed_reply_test {

using gw::test::ScriptedReply;
using gw::test::ScriptedServer;
using nlohmann::json;

namespace {

enum class ReplyKind { OpenAiCompletion, OpenAiStreamEvent, OllamaReply, OllamaStreamLine };

struct Field {
  const char* pointer;  // where in the reply
  const char* path;     // how the error names it
  const char* right;    // the JSON types that are right: "string", "array", "object", "count", "bool"
};

std::vector<Field> fieldsOf(ReplyKind kind) {
  switch (kind) {
    case ReplyKind::OpenAiCompletion:
      return {{"/model", "model", "string"},
              {"/choices", "choices", "array"},
              {"/choices/0", "choices[0]", "object"},
              {"/choices/0/message", "choices[0].message", "object"},
              {"/choices/0/message/content", "choices[0].message.content", "string array"},
              {"/choices/0/message/refusal", "choices[0].message.refusal", "string"},
              {"/choices/0/finish_reason", "choices[0].finish_reason", "string"},
              {"/usage", "usage", "object"},
              {"/usage/prompt_tokens", "usage.prompt_tokens", "count"},
              {"/usage/completion_tokens", "usage.completion_tokens", "count"},
              {"/error/message", "error.message", "string"}};
    case ReplyKind::OpenAiStreamEvent:
      return {{"/model", "model", "string"},
              {"/choices", "choices", "array"},
              {"/choices/0", "choices[0]", "object"},
              {"/choices/0/delta", "choices[0].delta", "object"},
              {"/choices/0/delta/content", "choices[0].delta.content", "string"},
              {"/choices/0/finish_reason", "choices[0].finish_reason", "string"},
              {"/usage", "usage", "object"},
              {"/usage/prompt_tokens", "usage.prompt_tokens", "count"},
              {"/usage/completion_tokens", "usage.completion_tokens", "count"},
              {"/error/message", "error.message", "string"}};
    case ReplyKind::OllamaReply:
    case ReplyKind::OllamaStreamLine:
      return {{"/model", "model", "string"},
              {"/message", "message", "object"},
              {"/message/content", "message.content", "string"},
              {"/done", "done", "bool"},
              {"/done_reason", "done_reason", "string"},
              {"/prompt_eval_count", "prompt_eval_count", "count"},
              {"/eval_count", "eval_count", "count"}};
  }
  return {};
}

// Each value that is wrong for `right`; null is "absent" for every field and is not among them.
std::vector<std::pair<std::string, json>> wrongValues(const std::string& right) {
  std::vector<std::pair<std::string, json>> all = {{"a number", 5},
                                                   {"a string", "text"},
                                                   {"a boolean", true},
                                                   {"an object", {{"k", 1}}},
                                                   {"an array", json::array({1})}};
  std::vector<std::pair<std::string, json>> out;
  for (auto& [name, value] : all) {
    const bool isRight = (right.find("string") != std::string::npos && value.is_string()) ||
                         (right.find("array") != std::string::npos && value.is_array()) ||
                         (right == "object" && value.is_object()) || (right == "bool" && value.is_boolean()) ||
                         (right == "count" && value.is_number());
    if (!isRight) out.emplace_back(name, value);
  }
  if (right == "count") {
    out.emplace_back("a negative number", -1);
    out.emplace_back("a fraction", 2.5);
    out.emplace_back("more than an int", 1e12);
  }
  return out;
}

const char* kindName(ReplyKind kind) {
  switch (kind) {
    case ReplyKind::OpenAiCompletion: return "openai completion";
    case ReplyKind::OpenAiStreamEvent: return "openai stream event";
    case ReplyKind::OllamaReply: return "ollama reply";
    case ReplyKind::OllamaStreamLine: return "ollama stream line";
  }
  return "?";
}

json completion() {
  json j = json::parse(gw::test::openAiCompletion(gw::test::validPlanJson()));
  j["choices"][0]["message"]["refusal"] = nullptr;
  return j;
}

json streamEvent() {
  return {{"id", "chatcmpl-test"},
          {"object", "chat.completion.chunk"},
          {"model", "test-vlm"},
          {"choices", {{{"index", 0}, {"delta", {{"content", gw::test::validPlanJson()}}}, {"finish_reason", nullptr}}}},
          {"usage", {{"prompt_tokens", 3}, {"completion_tokens", 4}}}};
}

json ollamaReply() { return json::parse(gw::test::ollamaChat(gw::test::validPlanJson())); }

// Sets `pointer` in `j` to `value`; an /error/... pointer adds the error object first.
json withValue(json j, const std::string& pointer, const json& value) {
  if (pointer.rfind("/error", 0) == 0) j["error"] = {{"message", "overloaded"}, {"type", "server_error"}};
  j[json::json_pointer(pointer)] = value;
  return j;
}

ScriptedReply replyFor(ReplyKind kind, const json& body) {
  ScriptedReply r;
  switch (kind) {
    case ReplyKind::OpenAiCompletion:
    case ReplyKind::OllamaReply:
      return gw::test::jsonReply(200, body.dump());
    case ReplyKind::OpenAiStreamEvent: {
      const json last = {{"id", "chatcmpl-test"}, {"object", "chat.completion.chunk"},
                         {"choices", {{{"index", 0}, {"delta", json::object()}, {"finish_reason", "stop"}}}}};
      return gw::test::sseReply("data: " + body.dump() + "\n\ndata: " + last.dump() + "\n\ndata: [DONE]\n\n");
    }
    case ReplyKind::OllamaStreamLine:
      r.headers = {{"Content-Type", "application/x-ndjson"}};
      r.body = body.dump() + "\n";
      return r;
  }
  return r;
}

gw::Result<gw::models::ChatReply> ask(ReplyKind kind, const ScriptedServer& server, gw::models::OpenAiOptions openAi = {}) {
  if (kind == ReplyKind::OllamaReply || kind == ReplyKind::OllamaStreamLine) {
    gw::models::OllamaOptions o;
    o.baseUrl = server.baseUrl();
    o.model = "llava:13b";
    o.stream = kind == ReplyKind::OllamaStreamLine;
    o.http.totalTimeoutS = 5;
    o.http.maxAttempts = 1;
    gw::models::OllamaBackend backend(o);
    return backend.chat(gw::test::planRequest());
  }
  openAi.baseUrl = server.baseUrl() + "/v1";
  openAi.model = "test-vlm";
  openAi.stream = kind == ReplyKind::OpenAiStreamEvent;
  openAi.http.totalTimeoutS = 5;
  openAi.http.maxAttempts = 1;
  gw::models::OpenAiBackend backend(openAi);
  return backend.chat(gw::test::planRequest());
}

}  // namespace


class WrongTypedReplyTest : public QObject {
  Q_OBJECT

 private slots:
  void each_wrong_type_of_each_field_is_an_error_naming_the_field_data();
  void each_wrong_type_of_each_field_is_an_error_naming_the_field();
  void the_unmodified_replies_are_read_data();
  void the_unmodified_replies_are_read();
  void a_reply_nested_100000_deep_is_an_error_data();
  void a_reply_nested_100000_deep_is_an_error();
  void the_key_is_redacted_in_streamed_text_even_when_split_over_events();
  void the_key_is_redacted_before_an_error_body_is_cut_short();
  void huge_and_infinite_timeouts_are_clamped_and_still_work_data();
  void huge_and_infinite_timeouts_are_clamped_and_still_work();
  void nan_zero_and_negative_timeouts_are_refused_data();
  void nan_zero_and_negative_timeouts_are_refused();
  void a_retry_after_that_is_garbage_is_ignored_data();
  void a_retry_after_that_is_garbage_is_ignored();
};

void WrongTypedReplyTest::each_wrong_type_of_each_field_is_an_error_naming_the_field_data() {
  QTest::addColumn<ReplyKind>("kind");
  QTest::addColumn<QString>("pointer");
  QTest::addColumn<QString>("path");
  QTest::addColumn<QString>("value");
  for (ReplyKind kind : {ReplyKind::OpenAiCompletion, ReplyKind::OpenAiStreamEvent, ReplyKind::OllamaReply,
                         ReplyKind::OllamaStreamLine})
    for (const Field& f : fieldsOf(kind))
      for (const auto& [name, value] : wrongValues(f.right))
        QTest::addRow("%s: %s is %s", kindName(kind), f.path, name.c_str())
            << kind << QString(f.pointer) << QString(f.path) << QString::fromStdString(value.dump());
}

void WrongTypedReplyTest::each_wrong_type_of_each_field_is_an_error_naming_the_field() {
  QFETCH(ReplyKind, kind);
  QFETCH(QString, pointer);
  QFETCH(QString, path);
  QFETCH(QString, value);
  const json base = kind == ReplyKind::OpenAiCompletion    ? completion()
                    : kind == ReplyKind::OpenAiStreamEvent ? streamEvent()
                                                           : ollamaReply();
  ScriptedServer server;
  server.push(replyFor(kind, withValue(base, pointer.toStdString(), json::parse(value.toStdString()))));
  const auto reply = ask(kind, server);
  QVERIFY2(!reply.ok(), "a wrong-typed field was accepted");
  const QString error = QString::fromStdString(reply.error());
  QVERIFY2(error.contains(path + " is ") || error.contains(path + "["), qPrintable(error));
  QVERIFY2(error.startsWith("unexpected reply: "), qPrintable(error));
}

void WrongTypedReplyTest::the_unmodified_replies_are_read_data() {
  QTest::addColumn<ReplyKind>("kind");
  QTest::newRow("openai completion") << ReplyKind::OpenAiCompletion;
  QTest::newRow("openai stream") << ReplyKind::OpenAiStreamEvent;
  QTest::newRow("ollama reply") << ReplyKind::OllamaReply;
  QTest::newRow("ollama stream") << ReplyKind::OllamaStreamLine;
}

// The baseline of the table above: with no field changed the same replies are answers (nulls for
// refusal, finish_reason and usage read as absent, as servers send them).
void WrongTypedReplyTest::the_unmodified_replies_are_read() {
  QFETCH(ReplyKind, kind);
  json base = kind == ReplyKind::OpenAiCompletion    ? completion()
              : kind == ReplyKind::OpenAiStreamEvent ? streamEvent()
                                                     : ollamaReply();
  if (kind == ReplyKind::OpenAiStreamEvent) base["usage"] = nullptr;
  ScriptedServer server;
  server.push(replyFor(kind, base));
  const auto reply = ask(kind, server);
  QVERIFY2(reply.ok(), reply.ok() ? "" : reply.error().c_str());
  QVERIFY2(reply->answerValid(), reply->answerError.c_str());
}

void WrongTypedReplyTest::a_reply_nested_100000_deep_is_an_error_data() {
  the_unmodified_replies_are_read_data();
}

// Parsed with a depth bound: no tree 100,000 deep is built, dumped or walked.
void WrongTypedReplyTest::a_reply_nested_100000_deep_is_an_error() {
  QFETCH(ReplyKind, kind);
  json base = kind == ReplyKind::OpenAiCompletion    ? completion()
              : kind == ReplyKind::OpenAiStreamEvent ? streamEvent()
                                                     : ollamaReply();
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  std::string body = base.dump();
  body.insert(1, "\"error\": " + deep + ", ");
  ScriptedReply r = replyFor(kind, base);
  if (kind == ReplyKind::OpenAiStreamEvent) r.body = "data: " + body + "\n\ndata: [DONE]\n\n";
  else r.body = body + (kind == ReplyKind::OllamaStreamLine ? "\n" : "");
  ScriptedServer server;
  server.push(r);
  const auto reply = ask(kind, server);
  QVERIFY(!reply.ok());
  QVERIFY2(reply.error().rfind("unexpected reply: ", 0) == 0, reply.error().c_str());
}

void WrongTypedReplyTest::the_key_is_redacted_in_streamed_text_even_when_split_over_events() {
  const std::string key = "sk-test-0123456789abcdef";
  ScriptedServer server;
  const std::string plan = gw::test::validPlanJson();
  // The key echoed across three events, cut inside it twice.
  server.push(gw::test::sseReply(gw::test::openAiStream({"note: sk-te", "st-01234567", "89abcdef end ", plan})));
  gw::models::OpenAiOptions o;
  std::string shown;
  o.onText = [&](const std::string& piece) { shown += piece; };
  o.apiKey = key;
  const auto reply = ask(ReplyKind::OpenAiStreamEvent, server, o);
  QVERIFY2(reply.ok(), reply.ok() ? "" : reply.error().c_str());
  QVERIFY2(shown.find("0123456789") == std::string::npos, shown.c_str());
  QVERIFY2(shown.find("note: [redacted] end ") == 0, shown.c_str());
  QVERIFY2(shown.find(plan) != std::string::npos, "the answer after the key was held back");
  QVERIFY(reply->raw.find(key) == std::string::npos);
}

void WrongTypedReplyTest::the_key_is_redacted_before_an_error_body_is_cut_short() {
  const std::string key = "sk-test-0123456789abcdef";
  ScriptedServer server;
  // The excerpt of an error keeps 200 characters: the key straddles that cut.
  server.push(gw::test::jsonReply(401, std::string(190, 'x') + key + " trailing text"));
  gw::models::OpenAiOptions o;
  o.apiKey = key;
  const auto reply = ask(ReplyKind::OpenAiCompletion, server, o);
  QVERIFY(!reply.ok());
  QVERIFY2(reply.error().find("sk-test-01") == std::string::npos, reply.error().c_str());
  QVERIFY2(reply.error().find("HTTP 401") != std::string::npos, reply.error().c_str());
}

void WrongTypedReplyTest::huge_and_infinite_timeouts_are_clamped_and_still_work_data() {
  QTest::addColumn<double>("seconds");
  QTest::newRow("1e7") << 1e7;
  QTest::newRow("inf") << std::numeric_limits<double>::infinity();
  QTest::newRow("1e300") << 1e300;
}

void WrongTypedReplyTest::huge_and_infinite_timeouts_are_clamped_and_still_work() {
  QFETCH(double, seconds);
  ScriptedServer server;
  server.push(gw::test::jsonReply(200, R"({"ok": true})"));
  gw::models::HttpRequest request;
  request.url = server.baseUrl() + "/v1/chat/completions";
  request.body = "{}";
  gw::models::HttpOptions options;
  options.totalTimeoutS = seconds;
  options.connectTimeoutS = seconds;
  const auto response = gw::models::httpPost(request, options);
  QVERIFY2(response.ok(), response.ok() ? "" : response.error().c_str());
  QCOMPARE(response->status, 200L);
}

void WrongTypedReplyTest::nan_zero_and_negative_timeouts_are_refused_data() {
  QTest::addColumn<double>("total");
  QTest::addColumn<double>("connect");
  QTest::newRow("NaN total") << std::numeric_limits<double>::quiet_NaN() << 10.0;
  QTest::newRow("zero total") << 0.0 << 10.0;
  QTest::newRow("negative connect") << 10.0 << -1.0;
  QTest::newRow("-inf connect") << 10.0 << -std::numeric_limits<double>::infinity();
}

void WrongTypedReplyTest::nan_zero_and_negative_timeouts_are_refused() {
  QFETCH(double, total);
  QFETCH(double, connect);
  ScriptedServer server;
  gw::models::HttpRequest request;
  request.url = server.baseUrl() + "/v1/chat/completions";
  gw::models::HttpOptions options;
  options.totalTimeoutS = total;
  options.connectTimeoutS = connect;
  const auto response = gw::models::httpPost(request, options);
  QVERIFY(!response.ok());
  QVERIFY2(response.error().rfind("bad timeout:", 0) == 0, response.error().c_str());
  QCOMPARE(server.requestCount(), std::size_t(0));
}

void WrongTypedReplyTest::a_retry_after_that_is_garbage_is_ignored_data() {
  QTest::addColumn<QString>("retryAfter");
  QTest::newRow("a word") << "soon";
  QTest::newRow("negative") << "-5";
  QTest::newRow("a fraction") << "1.5e9";
  QTest::newRow("binary noise") << QString::fromLatin1("\x01\x7f\xff");
  QTest::newRow("empty") << "";
}

void WrongTypedReplyTest::a_retry_after_that_is_garbage_is_ignored() {
  QFETCH(QString, retryAfter);
  QVERIFY(gw::models::parseRetryAfter(retryAfter.toStdString(), 1.7e9) < 0);
  ScriptedServer server;
  server.push(gw::test::jsonReply(429, R"({"error": {"message": "slow down"}})",
                                  {{"Retry-After", retryAfter.toStdString()}}));
  server.push(gw::test::jsonReply(200, R"({"ok": true})"));
  gw::models::HttpRequest request;
  request.url = server.baseUrl() + "/v1/chat/completions";
  gw::models::HttpOptions options;
  std::vector<double> waits;
  options.sleep = [&](double s, const gw::models::CancelFlag*) {
    waits.push_back(s);
    return true;
  };
  const auto response = gw::models::httpPost(request, options);
  QVERIFY2(response.ok(), response.ok() ? "" : response.error().c_str());
  QCOMPARE(response->status, 200L);
  QCOMPARE(waits.size(), std::size_t(1));
  QVERIFY2(waits[0] >= 0 && waits[0] <= options.backoffBaseS, qPrintable(QString::number(waits[0])));  // the backoff
}

GW_TEST_GUILESS_MAIN(WrongTypedReplyTest)

}  // namespace wrong_typed_reply_test

#include "wrong_typed_reply_test.moc"
