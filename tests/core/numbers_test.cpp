// core/numbers: whole-token parsing and '.'-only printing, the same in the C locale and under the
// comma locales a German or French desktop sets (QApplication adopts the desktop's locale).
#include "core/numbers.h"
#include "support/comma_locales.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <cmath>
#include <cstdlib>

namespace numbers_test {

using namespace gw;

class NumbersTest : public QObject {
  Q_OBJECT

  void checkParsing() {
    QFETCH(QString, text);
    QFETCH(bool, valid);
    QFETCH(double, value);
    const auto parsed = parseDouble(text.toStdString());
    QCOMPARE(parsed.has_value(), valid);
    if (valid) QCOMPARE(*parsed, value);
  }
  void parsingRows() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<bool>("valid");
    QTest::addColumn<double>("value");
    QTest::newRow("a fraction") << "0.45" << true << 0.45;
    QTest::newRow("a negative exponent") << "-1e-3" << true << -0.001;
    QTest::newRow("a leading plus") << "+2" << true << 2.0;
    QTest::newRow("no digit before the point") << ".5" << true << 0.5;
    QTest::newRow("an integer") << "17" << true << 17.0;
    QTest::newRow("a decimal comma") << "0,45" << false << 0.0;
    QTest::newRow("a unit after it") << "1.5cm" << false << 0.0;
    QTest::newRow("empty") << "" << false << 0.0;
    QTest::newRow("a space before it") << " 1" << false << 0.0;
    QTest::newRow("a space after it") << "1 " << false << 0.0;
    QTest::newRow("nan") << "nan" << false << 0.0;
    QTest::newRow("inf") << "inf" << false << 0.0;
    QTest::newRow("out of range") << "1e400" << false << 0.0;
    QTest::newRow("two signs") << "+-1" << false << 0.0;
    QTest::newRow("two points") << "1.2.3" << false << 0.0;
    QTest::newRow("a thousands separator") << "1,000.5" << false << 0.0;
  }

  void checkFormatting() {
    QCOMPARE(QString::fromStdString(formatFixed(0.5, 3)), QStringLiteral("0.500"));
    QCOMPARE(QString::fromStdString(formatFixed(-0.0001, 2)), QStringLiteral("0.00"));
    QCOMPARE(QString::fromStdString(formatFixed(-0.45, 2)), QStringLiteral("-0.45"));
    QCOMPARE(QString::fromStdString(formatFixed(1234567.891, 1)), QStringLiteral("1234567.9"));
    QCOMPARE(QString::fromStdString(formatGeneral(2.5)), QStringLiteral("2.5"));
    QCOMPARE(QString::fromStdString(formatGeneral(90)), QStringLiteral("90"));
    QCOMPARE(QString::fromStdString(formatGeneral(1e-7)), QStringLiteral("1e-07"));
    QCOMPARE(QString::fromStdString(formatShortest(0.1)), QStringLiteral("0.1"));
    const double awkward = 0.1 + 0.2;
    QCOMPARE(parseDouble(formatShortest(awkward)).value(), awkward);  // exact round trip
  }

 private slots:
  void parses_only_a_whole_finite_token_data() { parsingRows(); }
  void parses_only_a_whole_finite_token() { checkParsing(); }

  void prints_a_point_and_never_minus_zero() { checkFormatting(); }

  void reads_integers_whole_and_in_range() {
    QCOMPARE(parseInteger("42").value(), 42LL);
    QCOMPARE(parseInteger("+7").value(), 7LL);
    QCOMPARE(parseInteger("-3").value(), -3LL);
    QVERIFY(!parseInteger("99999999999999999999").has_value());
    QVERIFY(!parseInteger("4.5").has_value());
    QVERIFY(!parseInteger("").has_value());
    QVERIFY(!parseInteger("12a").has_value());
  }

  void names_the_tokens_strtod_reads_as_not_finite() {
    for (const char* t : {"nan", "NaN", "-inf", "+Infinity", "inf5"}) QVERIFY2(namesNonFinite(t), t);
    for (const char* t : {"", "1e400", "abc", "0.5", "in", "-"}) QVERIFY2(!namesNonFinite(t), t);
  }

  void a_number_prefix_stops_where_the_number_does() {
    const auto p = parseDoublePrefix("0.25, 0.5]");
    QVERIFY(p.has_value());
    QCOMPARE(p->value, 0.25);
    QCOMPARE(p->length, std::size_t(4));
    QVERIFY(!parseDoublePrefix("x1").has_value());
  }

  void a_comma_locale_changes_nothing_data() {
    QTest::addColumn<QString>("locale");
    for (const char* name : test::kCommaLocales) QTest::newRow(name) << QString::fromLatin1(name);
  }
  void a_comma_locale_changes_nothing() {
    QFETCH(QString, locale);
    if (!test::useLocale(locale.toLatin1().constData())) return;
    // The C library now reads "0.45" as 0: what the old code did under this locale.
    QCOMPARE(std::strtod("0.45", nullptr), 0.0);
    checkFormatting();
    QCOMPARE(parseDouble("0.45").value(), 0.45);
    QVERIFY(!parseDouble("0,45").has_value());
    test::restoreCLocale();
  }
};

GW_TEST_APPLESS_MAIN(NumbersTest)

}  // namespace numbers_test

#include "numbers_test.moc"
