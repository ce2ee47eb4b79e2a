// The fault matrix of the model link: one row per fault of an OpenAI-compatible server on
// 127.0.0.1 (connection refused, timeout, reset mid-body, 429 with Retry-After, 500, 503,
// truncated body, invalid JSON, split SSE events, wrong content type, a redirect, an endless
// slow body) and the handling expected of the backend: recovered after a retry, or an error of
// the stated class with nothing sent twice that should not be.
#include "models/openai_backend.h"
#include "support/chat_fixtures.h"
#include "support/scripted_server.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace http_fault_matrix_test {

using gw::test::ScriptedReply;
using gw::test::ScriptedServer;

namespace {

enum class Fault {
  ConnectRefused, Timeout, ResetMidBody, RetryAfter429, Error500, Error503Always, TruncatedBody,
  TruncatedAlways, InvalidJson, SplitSseEvents, WrongContentType, Redirect, EndlessSlowBody
};

ScriptedReply ok() { return gw::test::jsonReply(200, gw::test::openAiCompletion(gw::test::validPlanJson())); }

std::vector<ScriptedReply> script(Fault f) {
  ScriptedReply r;
  const std::string body = gw::test::openAiCompletion(gw::test::validPlanJson());
  switch (f) {
    case Fault::ConnectRefused: return {};
    case Fault::Timeout: r.kind = ScriptedReply::Kind::Hang; r.hangMs = 10000; return {r};
    case Fault::ResetMidBody:
      r.kind = ScriptedReply::Kind::Truncate, r.body = body, r.truncateAt = body.size() / 2, r.resetAtCut = true;
      return {r, ok()};
    case Fault::RetryAfter429:
      return {gw::test::jsonReply(429, R"({"error": {"message": "rate limited"}})", {{"Retry-After", "2"}}), ok()};
    case Fault::Error500: return {gw::test::jsonReply(500, R"({"error": {"message": "boom"}})"), ok()};
    case Fault::Error503Always: {
      const auto busy = gw::test::jsonReply(503, R"({"error": {"message": "overloaded"}})");
      return {busy, busy, busy, busy};
    }
    case Fault::TruncatedBody:
      r.kind = ScriptedReply::Kind::Truncate, r.body = body, r.truncateAt = 40;
      return {r, ok()};
    case Fault::TruncatedAlways:
      r.kind = ScriptedReply::Kind::Truncate, r.body = body, r.truncateAt = 40;
      return {r, r, r, r};
    case Fault::InvalidJson: return {gw::test::jsonReply(200, R"({"choices": [{"message": )")};
    case Fault::SplitSseEvents: {
      const std::string stream = gw::test::openAiStream({"{\"task_steps\": [", "{\"step_id\": 1, \"action\": \"release()\"}", "]}"});
      std::vector<std::size_t> cuts;
      for (std::size_t i = 1; i < stream.size(); i += 7) cuts.push_back(i);  // inside events and lines
      auto sse = gw::test::sseReply(stream, cuts);
      sse.pauseMs = 0;
      return {sse};
    }
    case Fault::WrongContentType:
      return {gw::test::jsonReply(200, "<html><body>502 Bad Gateway</body></html>", {{"Content-Type", "text/html"}})};
    case Fault::Redirect:
      return {gw::test::jsonReply(302, "", {{"Location", "http://198.51.100.7/steal"}})};
    case Fault::EndlessSlowBody: {
      r.body = std::string(100000, ' ');
      for (std::size_t i = 1; i < r.body.size(); ++i) r.splits.push_back(i);
      r.pauseMs = 50;
      return {r};
    }
  }
  return {};
}

int closedPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);  // nobody listens there now
  return ntohs(a.sin_port);
}

}  // namespace


class HttpFaultMatrixTest : public QObject {
  Q_OBJECT

 private slots:
  void each_fault_is_handled_as_its_row_says_data();
  void each_fault_is_handled_as_its_row_says();
};

void HttpFaultMatrixTest::each_fault_is_handled_as_its_row_says_data() {
  QTest::addColumn<Fault>("fault");
  QTest::addColumn<bool>("stream");
  QTest::addColumn<bool>("recovers");
  QTest::addColumn<QString>("error");      // the start of the error when it does not recover
  QTest::addColumn<int>("requests");       // requests the server saw
  QTest::addColumn<double>("firstWaitS");  // the pause before the first retry; -1: none, -2: any backoff
  QTest::newRow("connect refused") << Fault::ConnectRefused << false << false << "network error: cannot connect" << 0 << -2.0;
  QTest::newRow("timeout") << Fault::Timeout << false << false << "timed out:" << 1 << -1.0;
  QTest::newRow("reset mid-body, then an answer") << Fault::ResetMidBody << false << true << "" << 2 << -2.0;
  QTest::newRow("429 with Retry-After 2, then an answer") << Fault::RetryAfter429 << false << true << "" << 2 << 2.0;
  QTest::newRow("500, then an answer") << Fault::Error500 << false << true << "" << 2 << -2.0;
  QTest::newRow("503 on every attempt") << Fault::Error503Always << false << false << "HTTP 503" << 4 << -2.0;
  QTest::newRow("truncated body, then an answer") << Fault::TruncatedBody << false << true << "" << 2 << -2.0;
  QTest::newRow("truncated body on every attempt") << Fault::TruncatedAlways << false << false << "network error:" << 4 << -2.0;
  QTest::newRow("invalid JSON") << Fault::InvalidJson << false << false << "unexpected reply:" << 1 << -1.0;
  QTest::newRow("SSE events split every 7 bytes") << Fault::SplitSseEvents << true << true << "" << 1 << -1.0;
  QTest::newRow("wrong content type (an HTML error page)") << Fault::WrongContentType << false << false << "unexpected reply:" << 1 << -1.0;
  QTest::newRow("a redirect elsewhere is not followed") << Fault::Redirect << false << false << "HTTP 302" << 1 << -1.0;
  QTest::newRow("an endless slow body") << Fault::EndlessSlowBody << false << false << "timed out:" << 1 << -1.0;
}

void HttpFaultMatrixTest::each_fault_is_handled_as_its_row_says() {
  QFETCH(Fault, fault);
  QFETCH(bool, stream);
  QFETCH(bool, recovers);
  QFETCH(QString, error);
  QFETCH(int, requests);
  QFETCH(double, firstWaitS);
  ScriptedServer server;
  for (auto& r : script(fault)) server.push(r);
  gw::models::OpenAiOptions o;
  o.baseUrl = (fault == Fault::ConnectRefused ? "http://127.0.0.1:" + std::to_string(closedPort()) : server.baseUrl()) + "/v1";
  o.model = "test-vlm";
  o.apiKey = "sk-fault-matrix-key";
  o.stream = stream;
  o.http.totalTimeoutS = 1.5;
  o.http.connectTimeoutS = 1;
  std::vector<double> waits;
  o.http.sleep = [&](double s, const gw::models::CancelFlag*) {
    waits.push_back(s);
    return true;
  };
  gw::models::OpenAiBackend backend(o);
  const auto reply = backend.chat(gw::test::planRequest());
  if (recovers) {
    QVERIFY2(reply.ok(), reply.ok() ? "" : reply.error().c_str());
    QVERIFY2(reply->parsed.is_object(), reply->raw.c_str());
  } else {
    QVERIFY2(!reply.ok(), "a fault was taken as an answer");
    QVERIFY2(QString::fromStdString(reply.error()).startsWith(error), reply.error().c_str());
    QVERIFY(reply.error().find(o.apiKey) == std::string::npos);
  }
  QCOMPARE(int(server.requestCount()), requests);
  if (firstWaitS == -1) QVERIFY(waits.empty());
  if (firstWaitS == -2) QVERIFY(!waits.empty() && waits[0] <= o.http.backoffBaseS);
  if (firstWaitS >= 0) QCOMPARE(waits.at(0), firstWaitS);
}

GW_TEST_GUILESS_MAIN(HttpFaultMatrixTest)

}  // namespace http_fault_matrix_test

#include "http_fault_matrix_test.moc"
