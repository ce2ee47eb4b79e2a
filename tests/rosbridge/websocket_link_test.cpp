// The WebSocket link both live clients use (transport/websocket_link.h), against a real local
// WebSocket server: a refused connection is reported with the URL and retried after doubling
// delays up to the maximum; a server that drops the connection is reached again and the backoff
// starts over; close() stops reconnecting; drop() reconnects without a `closed` report.
#include "transport/websocket_link.h"

#include <QSignalSpy>
#include <QTcpServer>
#include <QtTest>

#include <tuple>

#include "support/rosbridge_test_server.h"
#include "support/test_main.h"

namespace websocket_link_test {

using gw::transport::WebSocketLink;
using gw::transport::WebSocketLinkSettings;

namespace {

WebSocketLinkSettings fast() {
  WebSocketLinkSettings s;
  s.initialBackoffMs = 20, s.maxBackoffMs = 80;
  return s;
}

// A port that nothing listens on (taken and released).
quint16 freePort() {
  QTcpServer probe;
  probe.listen(QHostAddress::LocalHost, 0);
  return probe.serverPort();
}

// A link opened on a local server, with spies on what it reports.
struct Connected {
  gw::test::RosbridgeTestServer server;
  WebSocketLink link{fast()};
  QSignalSpy opened{&link, &WebSocketLink::opened};
  QSignalSpy closed{&link, &WebSocketLink::closed};
  bool start() {
    if (!server.listen()) return false;
    link.open(server.url());
    return QTest::qWaitFor([&] { return opened.count() == 1; }, 5000);
  }
  std::tuple<gw::test::RosbridgeTestServer&, WebSocketLink&, QSignalSpy&, QSignalSpy&> parts() {
    return {server, link, opened, closed};
  }
};

}  // namespace

class WebSocketLinkTest : public QObject {
  Q_OBJECT

 private slots:
  void a_refused_connection_is_retried_after_doubling_delays_up_to_the_maximum() {
    WebSocketLink link(fast());
    QSignalSpy closed(&link, &WebSocketLink::closed);
    QSignalSpy retries(&link, &WebSocketLink::retryScheduled);
    const QUrl url(QStringLiteral("ws://127.0.0.1:%1").arg(freePort()));
    link.open(url);
    QTRY_VERIFY_WITH_TIMEOUT(retries.count() >= 4, 5000);
    QCOMPARE(closed[0][1].toBool(), false);
    QVERIFY2(closed[0][0].toString().startsWith("cannot connect to " + url.toString()),
             qPrintable(closed[0][0].toString()));
    QCOMPARE(retries[0][0].toInt(), 20);
    QCOMPARE(retries[1][0].toInt(), 40);
    QCOMPARE(retries[2][0].toInt(), 80);
    QCOMPARE(retries[3][0].toInt(), 80);
    QCOMPARE(retries[3][1].toInt(), 5);  // the attempt that comes next
    QVERIFY(!link.isOpen());
  }

  void a_dropped_connection_is_opened_again_and_the_backoff_starts_over() {
    Connected c;
    QVERIFY(c.start());
    auto [server, link, opened, closed] = c.parts();  // references into c
    QVERIFY(link.isOpen());
    QCOMPARE(link.attempts(), 0);
    server.dropConnections();
    QTRY_COMPARE(closed.count(), 1);
    QCOMPARE(closed[0][1].toBool(), true);
    QVERIFY2(closed[0][0].toString().contains("closed the connection"), qPrintable(closed[0][0].toString()));
    QTRY_COMPARE(opened.count(), 2);
    QCOMPARE(link.nextBackoffMs(), 20);
    QCOMPARE(server.connectionsAccepted(), 2);
  }

  void close_stops_reconnecting_and_drop_reconnects_without_a_closed_report() {
    Connected c;
    QVERIFY(c.start());
    auto [server, link, opened, closed] = c.parts();  // references into c
    link.drop();
    QVERIFY(!link.isOpen());
    QTRY_COMPARE(opened.count(), 2);
    QCOMPARE(closed.count(), 0);
    link.close();
    QVERIFY(!link.wanted());
    QTest::qWait(200);  // more than every backoff delay
    QCOMPARE(opened.count(), 2);
    QCOMPARE(closed.count(), 0);
    QVERIFY(!link.socket());
  }
};

GW_TEST_GUILESS_MAIN(WebSocketLinkTest)

}  // namespace websocket_link_test

#include "websocket_link_test.moc"
