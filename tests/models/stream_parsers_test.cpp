// The streamed-reply parsers give the same events however the bytes are cut: at every byte
// boundary, one byte at a time, with LF, CRLF or CR line endings.
#include "models/stream_parsers.h"
#include "support/scripted_server.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace stream_parsers_test {

class StreamParsersTest : public QObject {
  Q_OBJECT

 private slots:
  void sse_events_are_the_same_at_every_split_point_data();
  void sse_events_are_the_same_at_every_split_point();
  void sse_joins_multi_line_data_and_skips_comments();
  void sse_dispatches_a_last_event_without_blank_line();
  void lines_split_on_cr_lf_even_when_cut_between_them();
  void an_overlong_line_stops_the_stream();
  void a_handler_can_stop_the_stream();
};

namespace {

std::vector<std::string> parseSse(const std::string& body, std::size_t cut) {
  std::vector<std::string> events;
  gw::models::SseParser parser([&](const std::string& event, const std::string& data) {
    events.push_back(event + "|" + data);
    return true;
  });
  parser.feed(body.data(), cut);
  parser.feed(body.data() + cut, body.size() - cut);
  parser.finish();
  return events;
}

}  // namespace

void StreamParsersTest::sse_events_are_the_same_at_every_split_point_data() {
  QTest::addColumn<QString>("body");
  QTest::newRow("openai stream with CRLF and LF") << QString::fromStdString(gw::test::openAiStream({"{\"a\"", ": \"é\"}"}));
  QTest::newRow("CR only") << QString("data: one\r\rdata: two\r\r");
  QTest::newRow("named events") << QString("event: delta\ndata: x\n\nevent: done\ndata: y\n\n");
}

void StreamParsersTest::sse_events_are_the_same_at_every_split_point() {
  QFETCH(QString, body);
  const std::string bytes = body.toStdString();
  const auto whole = parseSse(bytes, bytes.size());
  QVERIFY(!whole.empty());
  for (std::size_t cut = 0; cut <= bytes.size(); ++cut) QCOMPARE(parseSse(bytes, cut), whole);
  std::vector<std::string> byteByByte;
  gw::models::SseParser parser([&](const std::string& e, const std::string& d) {
    byteByByte.push_back(e + "|" + d);
    return true;
  });
  for (char c : bytes) parser.feed(&c, 1);
  parser.finish();
  QCOMPARE(byteByByte, whole);
}

void StreamParsersTest::sse_joins_multi_line_data_and_skips_comments() {
  const auto events = parseSse(": hello\nid: 4\nretry: 100\ndata: a\ndata:b\n\n\n\ndata: [DONE]\n\n", 5);
  QCOMPARE(events, (std::vector<std::string>{"message|a\nb", "message|[DONE]"}));
}

void StreamParsersTest::sse_dispatches_a_last_event_without_blank_line() {
  QCOMPARE(parseSse("data: tail", 4), (std::vector<std::string>{"message|tail"}));
}

void StreamParsersTest::lines_split_on_cr_lf_even_when_cut_between_them() {
  std::vector<std::string> lines;
  gw::models::LineSplitter splitter([&](const std::string& line) {
    lines.push_back(line);
    return true;
  });
  splitter.feed("a\r", 2);
  splitter.feed("\nb\n\nc", 5);
  splitter.finish();
  QCOMPARE(lines, (std::vector<std::string>{"a", "b", "", "c"}));
}

void StreamParsersTest::an_overlong_line_stops_the_stream() {
  gw::models::LineSplitter splitter([](const std::string&) { return true; }, 8);
  const std::string big(20, 'x');
  QVERIFY(!splitter.feed(big.data(), big.size()));
  QVERIFY(splitter.overflowed());
}

void StreamParsersTest::a_handler_can_stop_the_stream() {
  int seen = 0;
  gw::models::SseParser parser([&](const std::string&, const std::string&) { return ++seen < 2; });
  const std::string body = "data: 1\n\ndata: 2\n\ndata: 3\n\n";
  QVERIFY(!parser.feed(body.data(), body.size()));
  QCOMPARE(seen, 2);
}

GW_TEST_GUILESS_MAIN(StreamParsersTest)

}  // namespace stream_parsers_test

#include "stream_parsers_test.moc"
