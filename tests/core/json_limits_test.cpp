// core/json_limits: the one bounded parse of outside JSON and CBOR refuses a document nested a
// million deep at once (no crash, no tree), one larger than its limit, and text that is not JSON,
// each with a message naming the source; and no source under pipeline/, widgets/ or app/ calls
// nlohmann's parser itself (issue 23: every reader of outside JSON goes through core).
#include "core/json_limits.h"
#include "support/test_main.h"

#include <QElapsedTimer>
#include <QtTest/QtTest>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace json_limits_test {

using namespace gw;
namespace fs = std::filesystem;

namespace {

// A direct use of nlohmann's parsers (text, CBOR, MessagePack, BSON, UBJSON, SAX, the _json
// literal), however the json type is spelled.
const std::regex& directParse() {
  static const std::regex re(
      R"((json|basic_json<[^>]*>)\s*::\s*(parse|accept|sax_parse|from_cbor|from_msgpack|from_bson|from_ubjson|from_bjdata)\s*\(|"\s*_json\b|\b_json_pointer\b)");
  return re;
}

std::string withoutComments(const std::string& line) {
  const auto at = line.find("//");
  return at == std::string::npos ? line : line.substr(0, at);
}

}  // namespace

class JsonLimitsTest : public QObject {
  Q_OBJECT

 private slots:
  void a_document_nested_a_million_deep_is_refused_at_once() {
    for (const char* open : {"[", "{\"a\":"}) {
      std::string text;
      for (int i = 0; i < 1000000; ++i) text += open;
      QElapsedTimer clock;
      clock.start();
      auto j = parseJsonBounded(text, "scene.json");
      QVERIFY(!j);
      QVERIFY2(j.error().find("scene.json") == 0, j.error().c_str());
      QVERIFY2(j.error().find("nested more than 64 levels") != std::string::npos, j.error().c_str());
      QVERIFY(clock.elapsed() < 2000);
    }
  }

  void the_limit_is_the_depth_given() {
    std::string ok = std::string(64, '[') + std::string(64, ']');
    QVERIFY(parseJsonBounded(ok, "x"));
    std::string deep = std::string(65, '[') + std::string(65, ']');
    QVERIFY(!parseJsonBounded(deep, "x"));
    QVERIFY(parseJsonBounded(deep, "x", 65));
    QVERIFY(parseJsonOrDiscarded(deep, "x").is_discarded());
    QCOMPARE(parseJsonOrDiscarded(ok, "x").dump().size(), ok.size());
  }

  void a_document_larger_than_the_limit_is_refused_before_it_is_read() {
    auto j = parseJsonBounded("[1, 2, 3]", "reply.json", kMaxJsonDepth, 8);
    QVERIFY(!j);
    QVERIFY2(j.error() == "reply.json is 9 bytes, more than the 8 this reader accepts", j.error().c_str());
  }

  void text_that_is_not_json_names_the_source_and_the_place() {
    auto j = parseJsonBounded("{\"a\": 1,\n \"b\": tru}", "plan.json");
    QVERIFY(!j);
    QVERIFY2(j.error().find("plan.json is not valid JSON (") == 0, j.error().c_str());
    QVERIFY2(j.error().find("line 2") != std::string::npos, j.error().c_str());
    QVERIFY(!parseJsonBounded("", "empty"));
    QVERIFY(!parseJsonBounded("{} {}", "two values"));
    QVERIFY(!parseJsonBounded("[1e400]", "a number too large"));  // nlohmann would throw out_of_range
    auto good = parseJsonBounded(R"({"name": "Gr\u00fc\u00dfe", "n": [1, 2.5, null]})", "x");
    QVERIFY(good);
    QCOMPARE(QString::fromStdString((*good)["name"].get<std::string>()), QString::fromUtf8("Grüße"));
  }

  void cbor_is_bounded_the_same_way() {
    std::vector<std::uint8_t> deep(1000000, 0x81);  // arrays of one element, a million deep
    auto j = parseCborBounded(deep.data(), deep.size(), "a frame");
    QVERIFY(!j);
    QVERIFY2(j.error().find("nested more than") != std::string::npos, j.error().c_str());
    const std::uint8_t hugeString[] = {0x7b, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xf0, 'a'};  // text of 2^64-16 bytes
    QVERIFY(!parseCborBounded(hugeString, sizeof hugeString, "a frame"));
    const std::uint8_t ok[] = {0xa1, 0x61, 'a', 0x01};  // {"a": 1}
    auto value = parseCborBounded(ok, sizeof ok, "a frame");
    QVERIFY(value);
    QCOMPARE((*value)["a"].get<int>(), 1);
  }

  void invalid_utf8_is_dumped_with_replacement_characters() {
    nlohmann::json j = {{"name", std::string(199, 'a') + "\xc3"}};
    QVERIFY_THROWS_EXCEPTION(nlohmann::json::exception, (void)j.dump());
    const std::string text = dumpLenient(j);
    QVERIFY(text.find("\xef\xbf\xbd") != std::string::npos);  // U+FFFD
  }

  void the_source_scan_finds_a_direct_parse() {  // the check below can fail
    for (const char* line : {"auto j = nlohmann::json::parse(text);", "json j = json::parse (s, nullptr, false);",
                             "auto v = nlohmann::json::from_cbor(bytes);", "auto j = R\"({})\"_json;",
                             "nlohmann::ordered_json::parse(text)"})
      QVERIFY2(std::regex_search(std::string(line), directParse()), line);
    for (const char* line : {"auto j = parseJsonBounded(text, path);", "TextTemplate::parse(text, origin, 1)",
                             "void SettingsDialog::accept() {"})
      QVERIFY2(!std::regex_search(std::string(line), directParse()), line);
  }

  void no_source_outside_core_calls_nlohmanns_parser() {
    std::vector<std::string> offenders;
    int scanned = 0;
    for (const char* folder : {"pipeline", "widgets", "app"}) {
      const fs::path root = fs::path(GW_SOURCE_DIR) / folder;
      QVERIFY2(fs::is_directory(root), root.c_str());
      for (const auto& entry : fs::recursive_directory_iterator(root)) {
        const std::string ext = entry.path().extension().string();
        if (!entry.is_regular_file() || (ext != ".cpp" && ext != ".h")) continue;
        if (entry.path().parent_path() == fs::path(GW_SOURCE_DIR) / "pipeline" / "core") continue;
        ++scanned;
        std::ifstream in(entry.path());
        std::string line;
        for (int n = 1; std::getline(in, line); ++n)
          if (std::regex_search(withoutComments(line), directParse()))
            offenders.push_back(fs::relative(entry.path(), GW_SOURCE_DIR).string() + ":" + std::to_string(n) +
                                ": " + line);
      }
    }
    QVERIFY(scanned > 100);
    std::string list;
    for (const auto& o : offenders) list += "\n  " + o;
    QVERIFY2(offenders.empty(),
             ("parse outside JSON with gw::parseJsonBounded (core/json_limits.h), not nlohmann directly:" + list)
                 .c_str());
  }
};

GW_TEST_GUILESS_MAIN(JsonLimitsTest)

}  // namespace json_limits_test

#include "json_limits_test.moc"
