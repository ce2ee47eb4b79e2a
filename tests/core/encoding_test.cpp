// core/encoding: base64 against RFC 4648's test vectors and Qt's independent codec (every length,
// random bytes), what the decoder refuses, and the UTF-8 check that decides when a recorded reply
// needs base64.
#include "core/encoding.h"
#include "support/test_main.h"

#include <QByteArray>
#include <QRandomGenerator>
#include <QtTest/QtTest>

namespace encoding_test {

using namespace gw;

class EncodingTest : public QObject {
  Q_OBJECT

 private slots:
  void rfc_4648_vectors_encode_and_decode() {
    const std::pair<const char*, const char*> vectors[] = {{"", ""},         {"f", "Zg=="},       {"fo", "Zm8="},
                                                           {"foo", "Zm9v"},  {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="},
                                                           {"foobar", "Zm9vYmFy"}};
    for (const auto& [plain, encoded] : vectors) {
      QCOMPARE(base64Encode(plain), std::string(encoded));
      const auto decoded = base64Decode(encoded);
      QVERIFY2(decoded.has_value(), encoded);
      QCOMPARE(*decoded, std::string(plain));
    }
  }

  void every_length_agrees_with_qts_codec() {
    QRandomGenerator random(7);
    for (int length = 0; length < 200; ++length) {
      std::string bytes(std::size_t(length), '\0');
      for (auto& b : bytes) b = char(random.bounded(256));
      const std::string ours = base64Encode(bytes);
      const QByteArray theirs = QByteArray(bytes.data(), qsizetype(bytes.size())).toBase64();
      QCOMPARE(QByteArray::fromStdString(ours), theirs);
      const auto back = base64Decode(ours);
      QVERIFY(back.has_value());
      QCOMPARE(*back, bytes);
    }
  }

  void a_megabyte_round_trips() {
    std::string bytes(std::size_t(1) << 20, '\0');
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = char(i * 2654435761u >> 24);
    const auto back = base64Decode(base64Encode(bytes));
    QVERIFY(back.has_value());
    QVERIFY(*back == bytes);
  }

  void line_breaks_and_spaces_are_ignored() {
    QCOMPARE(base64Decode("Zm9v\nYmFy").value_or("?"), std::string("foobar"));
    QCOMPARE(base64Decode("Zm9v\r\nYg==\n").value_or("?"), std::string("foob"));
    QCOMPARE(base64Decode("  Zm9vYmE=  ").value_or("?"), std::string("fooba"));
  }

  void refusals() {
    QFETCH(QString, text);
    QVERIFY2(!base64Decode(text.toStdString()).has_value(), qPrintable(text));
  }
  void refusals_data() {
    QTest::addColumn<QString>("text");
    QTest::newRow("a character outside the alphabet") << "Zm9v*mFy";
    QTest::newRow("url-safe alphabet") << "Zm9v_-Fy";
    QTest::newRow("data after the padding") << "Zg==Zm9v";
    QTest::newRow("a dangling sextet") << "Zm9vY";
    QTest::newRow("only padding") << "====";
  }

  void utf8_validity() {
    QVERIFY(isValidUtf8(""));
    QVERIFY(isValidUtf8("plain ascii {\"steps\": []}"));
    QVERIFY(isValidUtf8("Gr\xc3\xbc\xc3\x9f" "e \xe2\x82\xac \xf0\x9f\xa4\x96"));  // Grüße € 🤖
    QVERIFY(!isValidUtf8("\xff"));
    QVERIFY(!isValidUtf8("\xc3"));              // truncated
    QVERIFY(!isValidUtf8("\xc0\xaf"));          // overlong '/'
    QVERIFY(!isValidUtf8("\xed\xa0\x80"));      // a surrogate
    QVERIFY(!isValidUtf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  }

  // Issue 23, rows 3 and 4: a name of 199 'a' and an accented letter cut at 200 bytes.
  void truncation_never_cuts_inside_a_character() {
    const std::string name = std::string(199, 'a') + "\xc3\xa9";  // 199 'a' and é: 201 bytes
    const std::string cut = truncateUtf8(name, 200);
    QCOMPARE(cut, std::string(199, 'a'));
    QVERIFY(isValidUtf8(cut));
    QCOMPARE(truncateUtf8(name, 201), name);
    QCOMPARE(truncateUtf8("short", 200), std::string("short"));
    // Every cut of a text of 1-, 2-, 3- and 4-byte characters is valid UTF-8 and as long as it can be.
    const std::string mixed = "a\xc3\xa9\xe2\x82\xac\xf0\x9f\xa4\x96z\xf0\x9f\xa4\x96\xe2\x82\xac";
    const std::size_t starts[] = {0, 1, 3, 6, 10, 11, 15, 18};  // where each character begins
    for (std::size_t n = 0; n <= mixed.size(); ++n) {
      const std::string c = truncateUtf8(mixed, n);
      QVERIFY2(isValidUtf8(c), qPrintable(QString::number(n)));
      std::size_t best = 0;
      for (std::size_t s : starts)
        if (s <= n) best = s;
      QCOMPARE(c.size(), n == mixed.size() ? n : best);
    }
    // Bytes that are not UTF-8 are cut where asked, not searched back without end.
    QCOMPARE(truncateUtf8(std::string(10, '\x80'), 4).size(), std::size_t(4));
  }
};

GW_TEST_GUILESS_MAIN(EncodingTest)

}  // namespace encoding_test

#include "encoding_test.moc"
