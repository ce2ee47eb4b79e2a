// The HTTP transport against a real local server: retries with backoff on 5xx, 429 (honouring
// Retry-After) and broken connections, no retry on a timeout or a 4xx, cancellation from another
// thread, the reply-size cap, and messages that never show the API key.
#include "models/http_client.h"
#include "support/scratch.h"
#include "support/scripted_server.h"
#include "support/test_main.h"
#include "support/under_ci.h"

#include <QDir>
#include <QProcess>
#include <QStandardPaths>
#include <QtTest/QtTest>

#include <ctime>
#include <thread>

namespace http_client_test {

using gw::test::ScriptedReply;
using gw::test::ScriptedServer;
using gw::test::jsonReply;

namespace {

// Records the pauses instead of sleeping, so backoff is checked exactly and fast.
struct RecordingSleep {
  std::shared_ptr<std::vector<double>> waits = std::make_shared<std::vector<double>>();
  std::function<bool(double, const gw::models::CancelFlag*)> fn() {
    auto w = waits;
    return [w](double s, const gw::models::CancelFlag*) {
      w->push_back(s);
      return true;
    };
  }
};

gw::models::HttpRequest post(const ScriptedServer& server) {
  gw::models::HttpRequest r;
  r.url = server.baseUrl() + "/v1/chat/completions";
  r.body = R"({"model":"m"})";
  return r;
}

// Waits until the server saw a request (at most 5 s, so a broken client cannot hang the test).
void awaitRequest(const ScriptedServer& server) {
  for (int i = 0; i < 1000 && server.requestCount() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

gw::models::HttpOptions fastOptions(RecordingSleep& sleep) {
  gw::models::HttpOptions o;
  o.totalTimeoutS = 5;
  o.connectTimeoutS = 2;
  o.jitterSeed = 7;
  o.sleep = sleep.fn();
  return o;
}

ScriptedReply kind(ScriptedReply::Kind k) {
  ScriptedReply r;
  r.kind = k;
  return r;
}

}  // namespace

class HttpClientTest : public QObject {
  Q_OBJECT

 private slots:
  void retries_after_500_then_succeeds();
  void honours_retry_after_on_429();
  void gives_up_when_retry_after_is_beyond_the_limit();
  void backoff_doubles_with_jitter_until_attempts_run_out();
  void does_not_retry_a_client_error();
  void retries_after_a_connection_reset();
  void retries_a_truncated_body_and_reports_it_when_it_persists();
  void reports_a_refused_connection_as_a_network_error();
  void times_out_on_a_hang_without_retrying();
  void cancels_a_hanging_request_from_another_thread();
  void cancels_during_the_backoff_pause();
  void refuses_a_reply_larger_than_the_cap();
  void sends_json_and_the_headers_given();
  void never_shows_the_api_key_in_messages();
  void never_sends_loopback_requests_through_a_proxy();
  void refuses_a_server_whose_certificate_cannot_be_verified();
  void parses_retry_after_seconds_and_dates();
  void joins_urls_with_one_slash();
};

void HttpClientTest::retries_after_500_then_succeeds() {
  ScriptedServer server;
  server.push(jsonReply(500, R"({"error":{"message":"overloaded"}})"));
  server.push(jsonReply(200, R"({"ok":true})"));
  RecordingSleep sleep;
  auto r = gw::models::httpPost(post(server), fastOptions(sleep));
  QVERIFY2(r.ok(), r.error().c_str());
  QCOMPARE(r->status, 200L);
  QCOMPARE(r->attempts, 2);
  QCOMPARE(r->body, std::string(R"({"ok":true})"));
  QCOMPARE(server.requestCount(), std::size_t(2));
  QCOMPARE(sleep.waits->size(), std::size_t(1));
  QVERIFY(sleep.waits->at(0) >= 0.25 && sleep.waits->at(0) <= 0.5);
}

void HttpClientTest::honours_retry_after_on_429() {
  ScriptedServer server;
  server.push(jsonReply(429, R"({"error":{"message":"slow down"}})", {{"Retry-After", "2"}}));
  server.push(jsonReply(200, "{}"));
  RecordingSleep sleep;
  auto r = gw::models::httpPost(post(server), fastOptions(sleep));
  QVERIFY2(r.ok(), r.error().c_str());
  QCOMPARE(r->status, 200L);
  QCOMPARE(*sleep.waits, std::vector<double>{2.0});
}

void HttpClientTest::gives_up_when_retry_after_is_beyond_the_limit() {
  ScriptedServer server;
  server.push(jsonReply(429, R"({"error":{"message":"quota exceeded"}})", {{"Retry-After", "3600"}}));
  RecordingSleep sleep;
  auto r = gw::models::httpPost(post(server), fastOptions(sleep));
  QVERIFY(r.ok());
  QCOMPARE(r->status, 429L);
  QCOMPARE(r->retryAfterS, 3600.0);
  QVERIFY(sleep.waits->empty());
  const std::string message = gw::models::describeHttpError(*r, "http://x/v1/chat/completions", "");
  QVERIFY2(message.find("HTTP 429") != std::string::npos && message.find("quota exceeded") != std::string::npos,
           message.c_str());
  QVERIFY2(message.find("asks to wait 3600 s") != std::string::npos, message.c_str());
}

void HttpClientTest::backoff_doubles_with_jitter_until_attempts_run_out() {
  ScriptedServer server;
  server.setFallback(jsonReply(503, "Service Unavailable"));
  RecordingSleep sleep;
  gw::models::HttpOptions o = fastOptions(sleep);
  o.maxAttempts = 5;
  auto r = gw::models::httpPost(post(server), o);
  QVERIFY(r.ok());
  QCOMPARE(r->status, 503L);
  QCOMPARE(r->attempts, 5);
  QCOMPARE(sleep.waits->size(), std::size_t(4));
  for (std::size_t i = 0; i < sleep.waits->size(); ++i) {
    const double full = 0.5 * (1 << i);
    QVERIFY2(sleep.waits->at(i) >= full * 0.5 && sleep.waits->at(i) <= full, std::to_string(sleep.waits->at(i)).c_str());
  }
  QVERIFY(sleep.waits->at(0) != sleep.waits->at(1) / 2);  // jittered, not exactly doubling
  QVERIFY(gw::models::describeHttpError(*r, "u", "").find("after 5 attempts") != std::string::npos);
}

void HttpClientTest::does_not_retry_a_client_error() {
  ScriptedServer server;
  server.push(jsonReply(404, R"({"error":"model 'llava:99b' not found"})"));
  RecordingSleep sleep;
  auto r = gw::models::httpPost(post(server), fastOptions(sleep));
  QVERIFY(r.ok());
  QCOMPARE(r->status, 404L);
  QCOMPARE(server.requestCount(), std::size_t(1));
  const std::string message = gw::models::describeHttpError(*r, "http://h/api/chat", "");
  QVERIFY2(message.find("model 'llava:99b' not found") != std::string::npos, message.c_str());
  QVERIFY(message.find("check the base URL and the model name") != std::string::npos);
}

void HttpClientTest::retries_after_a_connection_reset() {
  ScriptedServer server;
  server.push(kind(ScriptedReply::Kind::Reset));
  server.push(jsonReply(200, R"({"after":"reset"})"));
  RecordingSleep sleep;
  auto r = gw::models::httpPost(post(server), fastOptions(sleep));
  QVERIFY2(r.ok(), r.error().c_str());
  QCOMPARE(r->body, std::string(R"({"after":"reset"})"));
  QCOMPARE(r->attempts, 2);
}

void HttpClientTest::retries_a_truncated_body_and_reports_it_when_it_persists() {
  ScriptedServer server;
  ScriptedReply cut = jsonReply(200, R"({"choices":[{"message":{"content":"a long answer"}}]})");
  cut.kind = ScriptedReply::Kind::Truncate;
  cut.truncateAt = 12;
  server.setFallback(cut);
  RecordingSleep sleep;
  gw::models::HttpOptions o = fastOptions(sleep);
  o.maxAttempts = 3;
  auto r = gw::models::httpPost(post(server), o);
  QVERIFY(!r.ok());
  QVERIFY2(r.error().rfind("network error:", 0) == 0, r.error().c_str());
  QVERIFY2(r.error().find("ended before it was complete") != std::string::npos, r.error().c_str());
  QVERIFY(r.error().find("after 3 attempts") != std::string::npos);
  QCOMPARE(server.requestCount(), std::size_t(3));
}

void HttpClientTest::reports_a_refused_connection_as_a_network_error() {
  int closedPort = 0;
  {
    ScriptedServer gone;
    closedPort = gone.port();
  }
  gw::models::HttpRequest r;
  r.url = "http://127.0.0.1:" + std::to_string(closedPort) + "/v1/chat/completions";
  r.body = "{}";
  RecordingSleep sleep;
  gw::models::HttpOptions o = fastOptions(sleep);
  o.maxAttempts = 2;
  auto result = gw::models::httpPost(r, o);
  QVERIFY(!result.ok());
  QVERIFY2(result.error().find("cannot connect to 127.0.0.1:" + std::to_string(closedPort)) != std::string::npos,
           result.error().c_str());
  QVERIFY(result.error().find("is the model server running?") != std::string::npos);
  QCOMPARE(sleep.waits->size(), std::size_t(1));
}

void HttpClientTest::times_out_on_a_hang_without_retrying() {
  ScriptedServer server;
  server.setFallback(kind(ScriptedReply::Kind::Hang));
  RecordingSleep sleep;
  gw::models::HttpOptions o = fastOptions(sleep);
  o.totalTimeoutS = 0.5;
  auto r = gw::models::httpPost(post(server), o);
  QVERIFY(!r.ok());
  QVERIFY2(r.error().rfind("timed out:", 0) == 0, r.error().c_str());
  QCOMPARE(server.requestCount(), std::size_t(1));
  QVERIFY(sleep.waits->empty());
}

void HttpClientTest::cancels_a_hanging_request_from_another_thread() {
  ScriptedServer server;
  server.setFallback(kind(ScriptedReply::Kind::Hang));
  gw::models::HttpOptions o;
  o.totalTimeoutS = 60;
  gw::models::CancelFlag cancel{false};
  std::thread canceller([&] {
    awaitRequest(server);
    cancel = true;
  });
  auto r = gw::models::httpPost(post(server), o, &cancel);
  canceller.join();
  QVERIFY(!r.ok());
  QVERIFY2(r.error().rfind("cancelled:", 0) == 0, r.error().c_str());
}

void HttpClientTest::cancels_during_the_backoff_pause() {
  ScriptedServer server;
  server.setFallback(jsonReply(500, "{}"));
  gw::models::HttpOptions o;
  o.backoffBaseS = 30;  // a pause far longer than the test may take
  o.backoffMaxS = 30;
  gw::models::CancelFlag cancel{false};
  std::thread canceller([&] {
    awaitRequest(server);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    cancel = true;
  });
  auto r = gw::models::httpPost(post(server), o, &cancel);
  canceller.join();
  QVERIFY(!r.ok());
  QVERIFY2(r.error().rfind("cancelled:", 0) == 0, r.error().c_str());
  QCOMPARE(server.requestCount(), std::size_t(1));
}

void HttpClientTest::refuses_a_reply_larger_than_the_cap() {
  ScriptedServer server;
  server.push(jsonReply(200, "\"" + std::string(100000, 'x') + "\""));
  RecordingSleep sleep;
  gw::models::HttpOptions o = fastOptions(sleep);
  o.maxResponseBytes = 4096;
  auto r = gw::models::httpPost(post(server), o);
  QVERIFY(!r.ok());
  QVERIFY2(r.error().rfind("reply too large:", 0) == 0, r.error().c_str());
  QCOMPARE(server.requestCount(), std::size_t(1));
}

void HttpClientTest::sends_json_and_the_headers_given() {
  ScriptedServer server;
  server.push(jsonReply(200, "{}"));
  gw::models::HttpRequest req = post(server);
  req.headers.push_back("X-Test: yes");
  req.body = std::string(300000, ' ') + "{}";  // big enough that curl would otherwise ask 100-continue
  RecordingSleep sleep;
  auto r = gw::models::httpPost(req, fastOptions(sleep));
  QVERIFY2(r.ok(), r.error().c_str());
  const auto got = server.requests().at(0);
  QCOMPARE(got.method, std::string("POST"));
  QCOMPARE(got.path, std::string("/v1/chat/completions"));
  QCOMPARE(got.headers.at("content-type"), std::string("application/json"));
  QCOMPARE(got.headers.at("x-test"), std::string("yes"));
  QVERIFY(got.headers.count("expect") == 0);
  QCOMPARE(got.body.size(), req.body.size());
}

void HttpClientTest::never_shows_the_api_key_in_messages() {
  const std::string key = "sk-test-0123456789abcdef";
  ScriptedServer server;
  server.push(jsonReply(401, R"({"error":{"message":"Incorrect API key provided: )" + key + R"("}})"));
  gw::models::HttpRequest req = post(server);
  req.headers.push_back("Authorization: Bearer " + key);
  req.secret = key;
  RecordingSleep sleep;
  auto r = gw::models::httpPost(req, fastOptions(sleep));
  QVERIFY(r.ok());
  QCOMPARE(server.requests().at(0).headers.at("authorization"), "Bearer " + key);
  const std::string message = gw::models::describeHttpError(*r, req.url, key);
  QVERIFY2(message.find(key) == std::string::npos, message.c_str());
  QVERIFY(message.find("[redacted]") != std::string::npos);
  QVERIFY(message.find("check the API key") != std::string::npos);
}

void HttpClientTest::never_sends_loopback_requests_through_a_proxy() {
  ScriptedServer server;
  server.push(jsonReply(200, "{}"));
  qputenv("http_proxy", "http://127.0.0.1:9");  // nothing listens there
  qputenv("no_proxy", "example.org");
  RecordingSleep sleep;
  auto r = gw::models::httpPost(post(server), fastOptions(sleep));
  qunsetenv("http_proxy");
  qunsetenv("no_proxy");
  QVERIFY2(r.ok(), r.error().c_str());
  QCOMPARE(r->status, 200L);
}

// A real TLS server (openssl s_server) with a self-signed certificate: verification must refuse it.
void HttpClientTest::refuses_a_server_whose_certificate_cannot_be_verified() {
  const QString openssl = QStandardPaths::findExecutable("openssl");
  if (openssl.isEmpty()) GW_SKIP_OR_FAIL_UNDER_CI("openssl is not installed (apt-get install openssl)");
  const QString dir = QString(gw::test::scratchDir());
  QDir().mkpath(dir);
  QProcess make;
  make.start(openssl, {"req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=127.0.0.1",
                       "-keyout", dir + "/key.pem", "-out", dir + "/cert.pem"});
  QVERIFY(make.waitForFinished(30000) && make.exitCode() == 0);
  const int port = [] {
    ScriptedServer probe;  // borrow a free port, then release it for s_server
    return probe.port();
  }();
  QProcess server;
  server.start(openssl, {"s_server", "-quiet", "-www", "-accept", QString::number(port), "-cert", dir + "/cert.pem",
                         "-key", dir + "/key.pem"});
  QVERIFY(server.waitForStarted(10000));
  gw::models::HttpRequest req;
  req.url = "https://127.0.0.1:" + std::to_string(port) + "/v1/chat/completions";
  req.body = "{}";
  gw::models::HttpOptions o;
  o.maxAttempts = 20;  // connection refused while s_server starts is retried; a TLS failure is not
  o.backoffBaseS = 0.1;
  o.backoffMaxS = 0.2;
  auto r = gw::models::httpPost(req, o);
  server.kill();
  server.waitForFinished(3000);
  QVERIFY(!r.ok());
  QVERIFY2(r.error().find("certificate could not be verified") != std::string::npos, r.error().c_str());
}

void HttpClientTest::parses_retry_after_seconds_and_dates() {
  QCOMPARE(gw::models::parseRetryAfter("7", 0), 7.0);
  QCOMPARE(gw::models::parseRetryAfter(" 12 ", 0), 12.0);
  QCOMPARE(gw::models::parseRetryAfter("Wed, 21 Oct 2015 07:28:00 GMT", 1445412470), 10.0);
  QCOMPARE(gw::models::parseRetryAfter("Wed, 21 Oct 2015 07:28:00 GMT", 1445412490), 0.0);
  QVERIFY(gw::models::parseRetryAfter("soon", 0) < 0);
  QVERIFY(gw::models::parseRetryAfter("", 0) < 0);
}

void HttpClientTest::joins_urls_with_one_slash() {
  QCOMPARE(gw::models::joinUrl("http://h:1/v1/", "/chat/completions"), std::string("http://h:1/v1/chat/completions"));
  QCOMPARE(gw::models::joinUrl("http://h:1/v1", "chat/completions"), std::string("http://h:1/v1/chat/completions"));
}

GW_TEST_GUILESS_MAIN(HttpClientTest)

}  // namespace http_client_test

#include "http_client_test.moc"
