// Recorded sessions: calls against a real local server are recorded (without the API key) and a
// replay answers them again in order, byte for byte, reports a request that differs from the
// recording, and reproduces recorded failures too.
#include "core/files.h"
#include "models/backend_factory.h"
#include "models/offline_planner.h"
#include "models/openai_backend.h"
#include "models/session.h"
#include "support/chat_fixtures.h"
#include "support/scratch.h"
#include "support/scripted_server.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <algorithm>

#include <filesystem>

namespace session_test {

using gw::test::ScriptedServer;
using gw::test::jsonReply;
using gw::test::openAiCompletion;
using nlohmann::json;

namespace {

const std::string kKey = "sk-session-key-0123456789";

std::string tmp(const std::string& name) {
  std::filesystem::create_directories(gw::test::scratchDir());
  return std::string(gw::test::scratchDir()) + "/" + name;
}

std::unique_ptr<gw::models::ModelBackend> openAi(const ScriptedServer& server) {
  gw::models::OpenAiOptions o;
  o.baseUrl = server.baseUrl() + "/v1";
  o.model = "test-vlm";
  o.apiKey = kKey;
  o.http.maxAttempts = 1;
  return std::make_unique<gw::models::OpenAiBackend>(o);
}

gw::models::ChatRequest variant(int i) {
  gw::models::ChatRequest r = gw::test::planRequest();
  r.user += "\nround " + std::to_string(i);
  return r;
}

}  // namespace

class SessionTest : public QObject {
  Q_OBJECT

 private slots:
  void replay_reproduces_a_recorded_session_exactly();
  void replay_reports_a_request_that_differs_from_the_recording();
  void lenient_replay_answers_and_keeps_the_difference();
  void replay_reports_calls_beyond_the_recording();
  void recording_never_contains_the_api_key();
  void recording_appends_when_asked_and_survives_each_call();
  void the_factory_records_and_replays_any_backend();
  void broken_session_files_are_refused_with_a_reason_data();
  void broken_session_files_are_refused_with_a_reason();
};

void SessionTest::replay_reproduces_a_recorded_session_exactly() {
  ScriptedServer server;
  const std::string invalidUtf8 = "not json \xff\xfe and \xc3 cut";
  server.push(jsonReply(200, openAiCompletion("```json\n" + gw::test::validPlanJson() + "\n```", 100, 20)));
  server.push(jsonReply(200, "{\"choices\":[{\"message\":{\"content\":\"" + std::string("not json ") +
                                 "\\u00ff\"}}]}"));
  server.push(jsonReply(503, R"({"error":{"message":"gone"}})"));
  const std::string path = tmp("exact.session.json");
  auto recorder = gw::models::RecordingBackend::create(openAi(server), path);
  QVERIFY2(recorder.ok(), recorder.error().c_str());
  std::vector<gw::Result<gw::models::ChatReply>> live;
  for (int i = 0; i < 3; ++i) live.push_back((*recorder)->chat(variant(i)));
  QCOMPARE((*recorder)->callCount(), std::size_t(3));
  QVERIFY(live[0].ok() && live[1].ok() && !live[2].ok());

  // A raw answer that is not UTF-8 must come back byte for byte too.
  auto calls = gw::models::loadSession(path);
  QVERIFY2(calls.ok(), calls.error().c_str());
  (*calls)[1].reply.raw = invalidUtf8;
  QVERIFY(gw::models::saveSession(path, *calls).ok());

  auto replay = gw::models::ReplayBackend::open(path);
  QVERIFY2(replay.ok(), replay.error().c_str());
  for (int i = 0; i < 3; ++i) {
    auto again = (*replay)->chat(variant(i));
    if (i == 2) {
      QVERIFY(!again.ok());
      QCOMPARE(again.error(), live[2].error());
      continue;
    }
    QVERIFY2(again.ok(), again.error().c_str());
    QCOMPARE(again->backend, std::string("replay"));
    QCOMPARE(again->model, live[i]->model);
    QCOMPARE(again->request, live[i]->request);
    QCOMPARE(again->raw, i == 1 ? invalidUtf8 : live[i]->raw);
    QCOMPARE(again->parsed, live[i]->parsed);
    QCOMPARE(again->answerError, live[i]->answerError);
    QCOMPARE(again->latencyMs, live[i]->latencyMs);
    QCOMPARE(again->usage.promptTokens, live[i]->usage.promptTokens);
    QCOMPARE(again->usage.completionTokens, live[i]->usage.completionTokens);
  }
  QCOMPARE((*replay)->remaining(), std::size_t(0));
  QCOMPARE(server.requestCount(), std::size_t(3));  // the replay never touched the server
}

void SessionTest::replay_reports_a_request_that_differs_from_the_recording() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  const std::string path = tmp("mismatch.session.json");
  auto recorder = gw::models::RecordingBackend::create(openAi(server), path);
  QVERIFY((*recorder)->chat(variant(1)).ok());
  auto replay = gw::models::ReplayBackend::open(path);
  auto changed = (*replay)->chat(variant(2));
  QVERIFY(!changed.ok());
  QVERIFY2(changed.error().find("differs from the recorded one at /user line 3: recorded 'round 1' but now 'round 2'") !=
               std::string::npos,
           changed.error().c_str());
  gw::models::ChatRequest otherImage = variant(1);
  otherImage.images[0].bytes += "x";
  QVERIFY((*replay)->chat(otherImage).error().find("/images/0/bytes") != std::string::npos);
  QVERIFY((*replay)->chat(variant(1)).ok());
}

void SessionTest::lenient_replay_answers_and_keeps_the_difference() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  const std::string path = tmp("lenient.session.json");
  auto recorder = gw::models::RecordingBackend::create(openAi(server), path);
  QVERIFY((*recorder)->chat(variant(1)).ok());
  auto replay = gw::models::ReplayBackend::open(path, gw::models::ReplayOptions{false});
  gw::models::ChatRequest warmer = variant(1);
  warmer.temperature = 0.7;
  auto reply = (*replay)->chat(warmer);
  QVERIFY2(reply.ok(), reply.error().c_str());
  QCOMPARE((*replay)->mismatches().size(), std::size_t(1));
  QVERIFY((*replay)->mismatches()[0].find("/temperature") != std::string::npos);
}

void SessionTest::replay_reports_calls_beyond_the_recording() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(gw::test::validPlanJson())));
  const std::string path = tmp("short.session.json");
  auto recorder = gw::models::RecordingBackend::create(openAi(server), path);
  QVERIFY((*recorder)->chat(variant(1)).ok());
  auto replay = gw::models::ReplayBackend::open(path);
  QVERIFY((*replay)->chat(variant(1)).ok());
  auto beyond = (*replay)->chat(variant(1));
  QVERIFY(!beyond.ok());
  QVERIFY2(beyond.error().find("has 1 calls; call 2 was not recorded") != std::string::npos, beyond.error().c_str());
}

void SessionTest::recording_never_contains_the_api_key() {
  ScriptedServer server;
  server.push(jsonReply(200, openAiCompletion(R"({"scene_description":{"objects":[]},"task_steps":[],"echo":")" + kKey + "\"}")));
  server.push(jsonReply(401, R"({"error":{"message":"Incorrect API key provided: )" + kKey + R"("}})"));
  const std::string path = tmp("secret.session.json");
  auto recorder = gw::models::RecordingBackend::create(openAi(server), path);
  QVERIFY((*recorder)->chat(variant(1)).ok());
  QVERIFY(!(*recorder)->chat(variant(2)).ok());
  QCOMPARE(server.requests().at(0).headers.at("authorization"), "Bearer " + kKey);
  auto text = gw::readFile(path);
  QVERIFY(text.ok());
  QVERIFY(text->find(kKey) == std::string::npos);
  QVERIFY(text->find("[redacted]") != std::string::npos);
  QVERIFY(text->find("HTTP 401") != std::string::npos);
}

void SessionTest::recording_appends_when_asked_and_survives_each_call() {
  const std::string path = tmp("append.session.json");
  gw::models::ChatRequest request;
  request.context = {{"kind", "vlm"}, {"task", "pick up the mug"},
                     {"objects", {{{"name", "mug"}, {"position", {0.4, 0.1, 0.03}}}}}};
  {
    auto recorder = gw::models::RecordingBackend::create(std::make_unique<gw::models::OfflinePlanner>(), path);
    QVERIFY((*recorder)->chat(request).ok());
    QCOMPARE(gw::models::loadSession(path)->size(), std::size_t(1));  // written after the call, not at the end
  }
  auto appending = gw::models::RecordingBackend::create(std::make_unique<gw::models::OfflinePlanner>(), path, true);
  QVERIFY((*appending)->chat(request).ok());
  QCOMPARE(gw::models::loadSession(path)->size(), std::size_t(2));
  auto fresh = gw::models::RecordingBackend::create(std::make_unique<gw::models::OfflinePlanner>(), path, false);
  QCOMPARE(gw::models::loadSession(path)->size(), std::size_t(0));
}

void SessionTest::the_factory_records_and_replays_any_backend() {
  const std::string path = tmp("factory.session.json");
  gw::models::BackendConfig record;
  record.kind = "offline";
  record.recordPath = path;
  auto recorder = gw::models::makeBackend(record);
  QVERIFY2(recorder.ok(), recorder.error().c_str());
  gw::models::ChatRequest request;
  request.context = {{"kind", "vlm"}, {"task", "pick up the mug"},
                     {"objects", {{{"name", "mug"}, {"position", {0.4, 0.1, 0.03}}}}}};
  auto live = (*recorder)->chat(request);
  QVERIFY(live.ok());
  gw::models::BackendConfig play;
  play.kind = "replay";
  play.replayPath = path;
  auto replay = gw::models::makeBackend(play);
  QVERIFY2(replay.ok(), replay.error().c_str());
  auto again = (*replay)->chat(request);
  QVERIFY(again.ok());
  QCOMPARE(again->raw, live->raw);
  QCOMPARE(again->model, std::string(gw::models::kOfflinePlannerModel));
  gw::models::BackendConfig unknown;
  unknown.kind = "gpt";
  QVERIFY(gw::models::makeBackend(unknown).error().find("unknown backend 'gpt'") != std::string::npos);
  gw::models::BackendConfig noModel;
  noModel.kind = "ollama";
  QVERIFY(gw::models::makeBackend(noModel).error().find("needs a model name") != std::string::npos);
}

void SessionTest::broken_session_files_are_refused_with_a_reason_data() {
  QTest::addColumn<QString>("content");
  QTest::addColumn<QString>("reason");
  QTest::newRow("not json") << "{calls" << "not a JSON session file";
  QTest::newRow("other format") << R"({"format":"x","version":1,"calls":[]})" << "not a Groundwork session";
  QTest::newRow("future version") << R"({"format":"groundwork-session","version":9,"calls":[]})" << "version 9";
  QTest::newRow("no calls") << R"({"format":"groundwork-session","version":1,"calls":[]})" << "no calls to replay";
  QTest::newRow("call without model") << R"({"format":"groundwork-session","version":1,"calls":[{"backend":"openai"}]})"
                                      << "call 1";
  QTest::newRow("bad base64")
      << R"({"format":"groundwork-session","version":1,"calls":[{"backend":"o","model":"m","chat_request":{},"raw_base64":"!!"}]})"
      << "not base64";
  // A recording edited by hand: each field of a call given another type names the field.
  const std::string call = R"({"backend":"o","model":"m","chat_request":{},"raw":"{}","usage":{"prompt_tokens":1}})";
  const std::vector<std::pair<std::string, std::string>> wrong = {
      {"/backend", "5"},          {"/model", "[1]"},           {"/answer_error", "5"},
      {"/latency_ms", "\"slow\""}, {"/usage", "\"many\""},       {"/usage/prompt_tokens", "\"x\""},
      {"/usage/completion_tokens", "-3"}, {"/error", "{}"},     {"/raw", "true"},
      {"/raw_base64", "7"}};
  for (const auto& [pointer, value] : wrong) {
    nlohmann::json c = nlohmann::json::parse(call);
    c[nlohmann::json::json_pointer(pointer)] = nlohmann::json::parse(value);
    const nlohmann::json doc = {{"format", "groundwork-session"}, {"version", 1}, {"calls", {c}}};
    std::string field = pointer.substr(1);
    std::replace(field.begin(), field.end(), '/', '.');
    QTest::addRow("%s is %s", field.c_str(), value.c_str())
        << QString::fromStdString(doc.dump()) << QString::fromStdString(field + " is ");
  }
  QTest::newRow("nested 100000 deep")
      << QString::fromStdString(R"({"format":"groundwork-session","version":1,"calls":)" + std::string(100000, '[') +
                                std::string(100000, ']') + "}")
      << "nested more than";
}

void SessionTest::broken_session_files_are_refused_with_a_reason() {
  QFETCH(QString, content);
  QFETCH(QString, reason);
  const std::string path = tmp("broken.session.json");
  QVERIFY(gw::writeFile(path, content.toStdString()).ok());
  auto replay = gw::models::ReplayBackend::open(path);
  QVERIFY(!replay.ok());
  QVERIFY2(replay.error().find(reason.toStdString()) != std::string::npos, replay.error().c_str());
  QVERIFY(replay.error().find(path) != std::string::npos);
}

GW_TEST_GUILESS_MAIN(SessionTest)

}  // namespace session_test

#include "session_test.moc"
