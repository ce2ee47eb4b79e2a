// app/commands/options: the one option layer of the subcommands. Every refusal names its option
// and is a usage error (the commands print it with usage() and exit 2): a number that is not one,
// a value out of range, an option given without its value, a required option not given.
#include "commands/cli.h"
#include "commands/options.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace options_test {

using namespace gw;
using namespace gw::app;

namespace {

// A parser with the options the rows use, parsed from `args` (argv[0] included).
struct Parsed {
  QCommandLineParser p;
  bool ok = false;
  explicit Parsed(const QStringList& args) {
    p.addOptions({{"tau", "A number with a default.", "T", "0.8"},
                  {"frames", "A whole number without a default.", "N"},
                  {"name", "Text.", "S"},
                  {"out", "Text with a default.", "DIR", "out"},
                  {"events", "A flag."}});
    ok = p.parse(args);
  }
};

QString errorOf(const Result<double>& r) { return r ? QString() : QString::fromStdString(r.error()); }
QString errorOf(const Result<long long>& r) { return r ? QString() : QString::fromStdString(r.error()); }

}  // namespace

class OptionsTest : public QObject {
  Q_OBJECT

 private slots:
  void text_is_utf8_or_the_default() {
    Parsed a({"x", "--name", QString::fromUtf8("M\xc3\xbcller Kr\xc3\xa4ne")});
    QVERIFY(a.ok);
    QCOMPARE(opt(a.p, "name"), std::string("M\xc3\xbcller Kr\xc3\xa4ne"));
    QCOMPARE(opt(a.p, "out"), std::string("out"));  // not given: its default
    QCOMPARE(opt(a.p, "frames"), std::string());    // not given, no default
  }

  void numbers_are_read_whole_within_their_range_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<double>("value");
    QTest::addColumn<QString>("error");
    QTest::newRow("the default") << QStringList{"x"} << 0.8 << QString();
    QTest::newRow("given") << QStringList{"x", "--tau", "0.25"} << 0.25 << QString();
    QTest::newRow("the lower end") << QStringList{"x", "--tau=0"} << 0.0 << QString();
    QTest::newRow("not a number") << QStringList{"x", "--tau", "high"} << 0.0
                                  << "--tau: expected a number from 0 to 0.999, got 'high'";
    QTest::newRow("a decimal comma") << QStringList{"x", "--tau", "0,5"} << 0.0
                                     << "--tau: expected a number from 0 to 0.999, got '0,5'";
    QTest::newRow("a unit after it") << QStringList{"x", "--tau", "0.5s"} << 0.0
                                     << "--tau: expected a number from 0 to 0.999, got '0.5s'";
    QTest::newRow("above the range") << QStringList{"x", "--tau", "1"} << 0.0
                                     << "--tau: expected a number from 0 to 0.999, got '1'";
    QTest::newRow("below the range") << QStringList{"x", "--tau", "-0.1"} << 0.0
                                     << "--tau: expected a number from 0 to 0.999, got '-0.1'";
    QTest::newRow("infinite") << QStringList{"x", "--tau", "inf"} << 0.0
                              << "--tau: expected a number from 0 to 0.999, got 'inf'";
    QTest::newRow("empty") << QStringList{"x", "--tau", ""} << 0.0
                           << "--tau: expected a number from 0 to 0.999, got ''";
  }
  void numbers_are_read_whole_within_their_range() {
    QFETCH(QStringList, args);
    QFETCH(double, value);
    QFETCH(QString, error);
    Parsed a(args);
    QVERIFY(a.ok);
    const auto tau = number(a.p, "tau", 0, 0.999);
    QCOMPARE(errorOf(tau), error);
    if (error.isEmpty()) QCOMPARE(*tau, value);
  }

  void whole_numbers_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<qlonglong>("value");
    QTest::addColumn<QString>("error");
    QTest::newRow("given") << QStringList{"x", "--frames", "12"} << 12LL << QString();
    QTest::newRow("the upper end") << QStringList{"x", "--frames", "100"} << 100LL << QString();
    QTest::newRow("a fraction") << QStringList{"x", "--frames", "1.5"} << 0LL
                                << "--frames: expected a whole number from 1 to 100, got '1.5'";
    QTest::newRow("an exponent") << QStringList{"x", "--frames", "1e2"} << 0LL
                                 << "--frames: expected a whole number from 1 to 100, got '1e2'";
    QTest::newRow("a trailing space") << QStringList{"x", "--frames", "7 "} << 0LL
                                      << "--frames: expected a whole number from 1 to 100, got '7 '";
    QTest::newRow("zero, out of range") << QStringList{"x", "--frames", "0"} << 0LL
                                        << "--frames: expected a whole number from 1 to 100, got '0'";
    QTest::newRow("too large for 64 bits") << QStringList{"x", "--frames", "99999999999999999999"} << 0LL
                                           << "--frames: expected a whole number from 1 to 100, got '99999999999999999999'";
    QTest::newRow("not given, no default") << QStringList{"x"} << 0LL << "--frames is required";
  }
  void whole_numbers() {
    QFETCH(QStringList, args);
    QFETCH(qlonglong, value);
    QFETCH(QString, error);
    Parsed a(args);
    QVERIFY(a.ok);
    const auto frames = integer(a.p, "frames", 1, 100);
    QCOMPARE(errorOf(frames), error);
    if (error.isEmpty()) QCOMPARE(*frames, static_cast<long long>(value));
  }

  void a_number_without_value_or_default_is_required() {
    Parsed a({"x"});
    QVERIFY(a.ok);
    QCOMPARE(errorOf(number(a.p, "frames", 0, 1)), QString("--frames is required"));
  }

  // An option given without its value is the parser's usage error, exit 2, naming the option.
  void a_missing_value_is_a_usage_error() {
    Parsed a({"x", "--tau"});
    QVERIFY(!a.ok);
    QVERIFY2(a.p.errorText().contains("tau"), qPrintable(a.p.errorText()));
    QCommandLineParser p;
    p.addOption({"tau", "A number.", "T", "0.8"});
    const auto code = parseOrExit(p, {"x", "--tau"}, "test");
    QVERIFY(code.has_value());
    QCOMPARE(*code, 2);
  }

  void parse_or_exit_goes_on_or_stops_with_2() {
    {
      QCommandLineParser p;
      p.addOption({"tau", "A number.", "T", "0.8"});
      QVERIFY(!parseOrExit(p, {"x", "--tau", "0.5"}, "test").has_value());
      QCOMPARE(*number(p, "tau", 0, 1), 0.5);
    }
    {
      QCommandLineParser p;
      const auto code = parseOrExit(p, {"x", "stray"}, "test");  // no positional arguments
      QVERIFY(code.has_value());
      QCOMPARE(*code, 2);
    }
    {
      QCommandLineParser p;
      const auto code = parseOrExit(p, {"x", "--no-such-option"}, "test");
      QVERIFY(code.has_value());
      QCOMPARE(*code, 2);
    }
    QCOMPARE(usage("--tau: expected a number"), 2);
    QCOMPARE(fail("x.pcd: no such file"), 1);
  }

  // The text parsers under number() and integer(), for values that are not a whole option.
  void text_parsers_name_the_option() {
    QCOMPARE(*numberOption("2.5", "home", -100, 100), 2.5);
    QCOMPARE(QString::fromStdString(numberOption("1e400", "home", -100, 100).error()),
             QString("--home: expected a number from -100 to 100, got '1e400'"));
    QCOMPARE(*integerOption("-3", "seed", -10, 10), -3LL);
    QCOMPARE(QString::fromStdString(integerOption("+", "seed", -10, 10).error()),
             QString("--seed: expected a whole number from -10 to 10, got '+'"));
  }
};

GW_TEST_GUILESS_MAIN(OptionsTest)

}  // namespace options_test

#include "options_test.moc"
