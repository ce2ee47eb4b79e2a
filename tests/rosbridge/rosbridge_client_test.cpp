// The rosbridge client against a real WebSocket peer on 127.0.0.1: topic and service round trips,
// malformed frames ignored, reconnection with exponential backoff, heartbeat loss detection.
#include "rosbridge/rosbridge_client.h"
#include "transport/ros_messages.h"

#include <QSignalSpy>
#include <QtTest>
#include <functional>
#include <memory>
#include <vector>

#include "support/rosbridge_test_server.h"
#include "support/test_main.h"

namespace rosbridge_client_test {

using namespace gw;
using rosbridge::RosbridgeClient;
using rosbridge::RosbridgeClientSettings;
using rosbridge::ServiceReply;

namespace {

bool waitConnected(RosbridgeClient& client, int ms = 5000) {
  if (client.isConnected()) return true;
  QSignalSpy spy(&client, &RosbridgeClient::connected);
  return spy.wait(ms) || client.isConnected();
}

// A frame the server sends (`send`) is ignored, counted and reported with `reported`; the link
// stays up and the next message arrives.
void expectIgnored(const std::function<void(test::RosbridgeTestServer&)>& send, const QString& reported) {
  test::RosbridgeTestServer server;
  QVERIFY(server.listen());
  RosbridgeClientSettings settings;
  settings.maxMessageBytes = 1 << 20;
  RosbridgeClient client(settings);
  client.connectTo(server.url());
  QVERIFY(waitConnected(client));
  client.subscribe("/chatter", "std_msgs/String");
  QTRY_VERIFY(server.isSubscribed("/chatter"));
  QSignalSpy lines(&client, &RosbridgeClient::statusLine);
  QSignalSpy messages(&client, &RosbridgeClient::topicMessage);
  QSignalSpy lost(&client, &RosbridgeClient::linkLost);

  send(server);
  server.publish("/chatter", {{"data", "after"}});
  QTRY_COMPARE(messages.count(), 1);
  QCOMPARE(client.framesIgnored(), 1);
  QCOMPARE(lost.count(), 0);
  QVERIFY(client.isConnected());
  bool said = false;
  for (const auto& args : lines) said = said || args[0].toString().contains(reported);
  QVERIFY2(said, qPrintable(lines.isEmpty() ? "no status line" : lines.last()[0].toString()));
}

}  // namespace

class RosbridgeClientTest : public QObject {
  Q_OBJECT

 private slots:
  void advertise_publish_subscribe_round_trip() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    RosbridgeClient client;
    client.connectTo(server.url());
    QVERIFY(waitConnected(client));
    client.advertise("/chatter", "std_msgs/String");
    client.subscribe("/chatter", "std_msgs/String", 100, 1);
    QTRY_VERIFY(server.isSubscribed("/chatter"));
    QSignalSpy messages(&client, &RosbridgeClient::topicMessage);
    QVERIFY(client.publish("/chatter", {{"data", "hello"}}));
    QTRY_COMPARE(messages.count(), 1);
    QCOMPARE(messages[0][0].toString(), QString("/chatter"));
    QCOMPARE(messages[0][1].value<nlohmann::json>()["data"].get<std::string>(),
             std::string("hello"));

    const auto& ops = server.received();
    QCOMPARE(server.count("advertise", "/chatter"), 1);
    QCOMPARE(server.count("subscribe", "/chatter"), 1);
    QCOMPARE(server.count("publish", "/chatter"), 1);
    for (const auto& r : ops) {
      if (r.frame["op"] == "advertise")
        QCOMPARE(r.frame["type"], nlohmann::json("std_msgs/String"));
      if (r.frame["op"] != "subscribe") continue;
      QCOMPARE(r.frame["type"], nlohmann::json("std_msgs/String"));
      QCOMPARE(r.frame["throttle_rate"], nlohmann::json(100));
      QCOMPARE(r.frame["queue_length"], nlohmann::json(1));
    }

    client.unsubscribe("/chatter");
    client.unadvertise("/chatter");
    QTRY_COMPARE(server.count("unadvertise", "/chatter"), 1);
    QCOMPARE(server.count("unsubscribe", "/chatter"), 1);
    QVERIFY(!server.isSubscribed("/chatter"));
  }

  void call_service_matches_each_response_to_its_id() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    RosbridgeClient client;
    client.connectTo(server.url());
    QVERIFY(waitConnected(client));
    std::vector<ServiceReply> replies(2);
    int answered = 0;
    const std::string a = client.callService(
        "/test/echo", {{"n", 1}}, [&](const ServiceReply& r) { replies[0] = r, ++answered; });
    const std::string b = client.callService(
        "/test/echo", {{"n", 2}}, [&](const ServiceReply& r) { replies[1] = r, ++answered; });
    QVERIFY(a != b);
    QTRY_COMPARE(answered, 2);
    for (int i = 0; i < 2; ++i) {
      QVERIFY2(replies[i].ok, replies[i].error.c_str());
      QVERIFY(replies[i].answered);
      QCOMPARE(replies[i].values["n"], nlohmann::json(i + 1));
    }
    const auto calls = server.serviceCalls("/test/echo");
    QCOMPARE(int(calls.size()), 2);
    QCOMPARE(calls[0]["id"].get<std::string>(), a);
    QCOMPARE(calls[1]["args"]["n"], nlohmann::json(2));
  }

  void failed_or_unanswered_service_calls_say_why_data() {
    QTest::addColumn<QString>("service");
    QTest::addColumn<bool>("answered");
    QTest::addColumn<QString>("expected");
    QTest::newRow("result_false") << "/test/fail" << true << "answered with a failure";
    QTest::newRow("no_response") << "/test/silent" << false << "within 150 ms";
  }
  void failed_or_unanswered_service_calls_say_why() {
    QFETCH(QString, service);
    QFETCH(bool, answered);
    QFETCH(QString, expected);
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    RosbridgeClient client;
    client.connectTo(server.url());
    QVERIFY(waitConnected(client));
    std::unique_ptr<ServiceReply> reply;
    client.callService(
        service.toStdString(), {},
        [&](const ServiceReply& r) { reply = std::make_unique<ServiceReply>(r); }, 150);
    QTRY_VERIFY(reply != nullptr);
    QVERIFY(!reply->ok);
    QCOMPARE(reply->answered, answered);
    QVERIFY2(QString::fromStdString(reply->error).contains(expected), reply->error.c_str());
    QVERIFY2(QString::fromStdString(reply->error).contains(service), reply->error.c_str());
  }

  void pending_calls_fail_when_the_connection_drops() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    RosbridgeClient client;
    client.connectTo(server.url());
    QVERIFY(waitConnected(client));
    std::unique_ptr<ServiceReply> reply;
    client.callService(
        "/test/silent", {},
        [&](const ServiceReply& r) { reply = std::make_unique<ServiceReply>(r); }, 60000);
    QTRY_COMPARE(server.count("call_service", "/test/silent"), 1);
    server.dropConnections();
    QTRY_VERIFY(reply != nullptr);
    QVERIFY(!reply->ok);
    QVERIFY2(QString::fromStdString(reply->error).contains("closed the connection"),
             reply->error.c_str());
  }

  void nothing_is_sent_or_queued_while_disconnected() {
    RosbridgeClient client;
    QVERIFY(!client.publish("/chatter", {{"data", "x"}}));
    std::unique_ptr<ServiceReply> reply;
    client.callService("/test/echo", {},
                       [&](const ServiceReply& r) { reply = std::make_unique<ServiceReply>(r); });
    QVERIFY(reply == nullptr);  // never inside the call
    QTRY_VERIFY(reply != nullptr);
    QVERIFY(QString::fromStdString(reply->error).contains("not connected"));
  }

  void malformed_server_frames_are_reported_and_ignored_data() {
    QTest::addColumn<QString>("frame");
    QTest::addColumn<QString>("reported");
    QTest::newRow("not_json") << "{\"op\": \"publish\", \"topic\": "
                              << "not JSON";
    QTest::newRow("binary_garbage") << QString::fromLatin1("\x01\x02\xff") << "not JSON";
    QTest::newRow("no_op") << "{\"topic\": \"/chatter\", \"msg\": {}}"
                           << "without an \"op\"";
    QTest::newRow("op_not_text") << "{\"op\": 7}"
                                 << "without an \"op\"";
    QTest::newRow("array") << "[1, 2, 3]"
                           << "without an \"op\"";
    QTest::newRow("publish_without_msg") << "{\"op\": \"publish\", \"topic\": \"/chatter\"}"
                                         << "without a topic name or a msg";
    QTest::newRow("unknown_op") << "{\"op\": \"fragment\", \"id\": \"x\"}"
                                << "does not handle";
    QTest::newRow("stray_response")
        << "{\"op\": \"service_response\", \"id\": \"nobody\", \"result\": true}"
        << "no pending call";
    QTest::newRow("huge") << QString(1100 * 1024, 'x') << "more than the";
    QTest::newRow("deeply_nested") << QString(100000, '[') << "not JSON";
  }
  void malformed_server_frames_are_reported_and_ignored() {
    QFETCH(QString, frame);
    QFETCH(QString, reported);
    expectIgnored([&](test::RosbridgeTestServer& server) { server.sendRaw(frame); }, reported);
  }

  // CBOR written by hand after RFC 8949 (not by the library that reads it), as rosbridge sends a
  // publish of a topic subscribed with "compression": "cbor": the uint8[] data as a byte string.
  void a_cbor_publish_reaches_its_topic_with_its_bytes_raw() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    RosbridgeClient client;
    client.connectTo(server.url());
    QVERIFY(waitConnected(client));
    client.subscribe("/t", "sensor_msgs/Image", 0, 1, RosbridgeClient::Compression::Cbor);
    QTRY_VERIFY(server.isSubscribed("/t"));
    bool asked = false;
    for (const auto& r : server.received())
      asked = asked || (r.frame.value("op", "") == "subscribe" && r.frame.value("compression", "") == "cbor");
    QVERIFY(asked);
    QSignalSpy messages(&client, &RosbridgeClient::topicMessage);
    // {"op": "publish", "topic": "/t", "msg": {"data": h'0102ff', "step": 3}}
    const char cbor[] = "\xa3\x62op\x67publish\x65topic\x62/t\x63msg\xa2\x64" "data\x43\x01\x02\xff\x64step\x03";
    server.sendRawBinary(QByteArray(cbor, sizeof cbor - 1));
    QTRY_COMPARE(messages.count(), 1);
    QCOMPARE(messages[0][0].toString(), QStringLiteral("/t"));
    const auto msg = messages[0][1].value<nlohmann::json>();
    auto bytes = transport::decodeByteField(msg, "data", "/t");
    QVERIFY2(bytes, bytes ? "" : bytes.error().c_str());
    QCOMPARE(*bytes, std::string("\x01\x02\xff", 3));
    QCOMPARE(msg["step"].get<int>(), 3);
    QCOMPARE(client.framesIgnored(), 0);
  }

  void malformed_binary_frames_are_reported_and_ignored_data() {
    QTest::addColumn<QByteArray>("frame");
    QTest::addColumn<QString>("reported");
    QTest::newRow("cut_short") << QByteArray("\xa3\x62op\x67pub", 9) << "not CBOR";
    QTest::newRow("bytes_after_the_document") << QByteArray("\xa0\x00", 2) << "not CBOR";
    QTest::newRow("a_tag") << QByteArray("\xc6\xa0", 2) << "not CBOR";
    QTest::newRow("byte_string_declaring_2_63_bytes")
        << QByteArray("\xa1\x61x\x5b\x7f\xff\xff\xff\xff\xff\xff\xff", 12) << "not CBOR";
    QTest::newRow("map_declaring_2_64_entries")
        << QByteArray("\xbb\xff\xff\xff\xff\xff\xff\xff\xff", 9) << "not CBOR";
    QTest::newRow("nested_100000_deep") << QByteArray(100000, '\x81') << "nested more than";
    QTest::newRow("an_array") << QByteArray("\x83\x01\x02\x03", 4) << "without an \"op\"";
    QTest::newRow("huge") << QByteArray(1100 * 1024, '\0') << "more than the";
  }
  void malformed_binary_frames_are_reported_and_ignored() {
    QFETCH(QByteArray, frame);
    QFETCH(QString, reported);
    expectIgnored([&](test::RosbridgeTestServer& server) { server.sendRawBinary(frame); }, reported);
  }

  void reconnects_with_doubling_backoff_and_restores_topics() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    const quint16 port = server.port();
    RosbridgeClientSettings settings;
    settings.initialBackoffMs = 20;
    settings.maxBackoffMs = 80;
    RosbridgeClient client(settings);
    QSignalSpy scheduled(&client, &RosbridgeClient::reconnectScheduled);
    QSignalSpy lost(&client, &RosbridgeClient::linkLost);
    client.connectTo(server.url());
    QVERIFY(waitConnected(client));
    client.advertise("/cmd", "std_msgs/String");
    client.subscribe("/feedback", "std_msgs/String", 0, 1);
    QTRY_VERIFY(server.isSubscribed("/feedback"));

    server.stopListening();
    server.dropConnections();
    QTRY_COMPARE(lost.count(), 1);
    QVERIFY2(lost[0][0].toString().contains("closed the connection"),
             qPrintable(lost[0][0].toString()));
    QTRY_VERIFY(scheduled.count() >= 5);
    const QList<int> expected = {20, 40, 80, 80, 80};
    for (int i = 0; i < expected.size(); ++i) {
      QCOMPARE(scheduled[i][0].toInt(), expected[i]);
      QCOMPARE(scheduled[i][1].toInt(), i + 1);
    }

    QVERIFY(server.listen(port));
    QVERIFY(waitConnected(client));
    QTRY_COMPARE(server.count("subscribe", "/feedback"), 2);
    QCOMPARE(server.count("advertise", "/cmd"), 2);
    QCOMPARE(server.received().back().connection, server.connectionsAccepted());

    // Success resets the backoff.
    scheduled.clear();
    server.dropConnections();
    QTRY_VERIFY(scheduled.count() >= 1);
    QCOMPARE(scheduled[0][0].toInt(), 20);
    QVERIFY(waitConnected(client));
    QCOMPARE(lost.count(), 2);
  }

  // A server that stops reading (no pongs) while it still publishes: a stream's client takes the
  // messages as proof of life until they stop too; the robot link's client (the default) does not.
  void a_streams_client_takes_messages_as_proof_of_life_the_robot_link_does_not() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    RosbridgeClientSettings settings;
    settings.heartbeatMs = 100;
    settings.heartbeatTimeoutMs = 800;
    settings.reconnect = false;
    RosbridgeClient strict(settings);
    settings.trafficKeepsAlive = true;
    RosbridgeClient stream(settings);
    QSignalSpy strictLost(&strict, &RosbridgeClient::linkLost), streamLost(&stream, &RosbridgeClient::linkLost);
    for (RosbridgeClient* c : {&strict, &stream}) {
      c->subscribe("/chatter", "std_msgs/String");
      c->connectTo(server.url());
      QVERIFY(waitConnected(*c));
    }
    QTRY_COMPARE_WITH_TIMEOUT(server.count("subscribe", "/chatter"), 2, 5000);
    server.pause();
    for (int i = 0; i < 20; ++i) {  // 2 s of messages, 2.5 times the timeout
      server.publish("/chatter", {{"data", "tick " + std::to_string(i)}});
      QTest::qWait(100);
    }
    QCOMPARE(streamLost.count(), 0);
    QVERIFY(stream.isConnected());
    QVERIFY(strictLost.count() >= 1);
    QVERIFY2(strictLost[0][0].toString().contains("no answer to heartbeats"), qPrintable(strictLost[0][0].toString()));
    // The messages stop too: now the stream's client loses the link as well.
    QVERIFY(streamLost.wait(5000));
    QVERIFY2(streamLost[0][0].toString().contains("no answer to heartbeats"), qPrintable(streamLost[0][0].toString()));
    server.resume();
  }

  void heartbeat_timeout_is_detected_when_the_server_stops_reading() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    RosbridgeClientSettings settings;
    settings.heartbeatMs = 100;
    settings.heartbeatTimeoutMs = 800;
    settings.initialBackoffMs = 50;
    RosbridgeClient client(settings);
    QSignalSpy lost(&client, &RosbridgeClient::linkLost);
    client.connectTo(server.url());
    QVERIFY(waitConnected(client));
    QTest::qWait(1600);  // twice the timeout: pongs keep the link up
    QCOMPARE(lost.count(), 0);
    QVERIFY(client.isConnected());

    server.pause();
    QVERIFY(lost.wait(5000));
    QVERIFY2(lost[0][0].toString().contains("no answer to heartbeats"),
             qPrintable(lost[0][0].toString()));
    QVERIFY(!client.isConnected() || lost.count() >= 1);

    server.resume();
    QTRY_VERIFY_WITH_TIMEOUT(client.isConnected(), 5000);
    const int lossesBefore = lost.count();
    QTest::qWait(1600);
    QCOMPARE(lost.count(), lossesBefore);
    QVERIFY(server.connectionsAccepted() >= 2);
  }

  void disconnect_from_server_stops_reconnecting() {
    test::RosbridgeTestServer server;
    QVERIFY(server.listen());
    RosbridgeClientSettings settings;
    settings.initialBackoffMs = 20;
    RosbridgeClient client(settings);
    QSignalSpy lost(&client, &RosbridgeClient::linkLost);
    client.connectTo(server.url());
    QVERIFY(waitConnected(client));
    client.disconnectFromServer();
    QCOMPARE(client.state(), RosbridgeClient::State::Disconnected);
    QTest::qWait(200);
    QCOMPARE(server.connectionsAccepted(), 1);
    QCOMPARE(lost.count(), 0);
  }
};

GW_TEST_GUILESS_MAIN(RosbridgeClientTest)

}  // namespace rosbridge_client_test

#include "rosbridge_client_test.moc"
