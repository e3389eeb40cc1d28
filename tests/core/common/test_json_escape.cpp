// The JSON string-escape decoder shared by the config reader and the label-file scanner: every
// escape of RFC 8259 section 7 against its known UTF-8 bytes, surrogate pairs at the edges of
// their ranges, each error with the index it is reported at, agreement with nlohmann::json on
// random escapes, and the config reader's messages and columns built on it.
#include "core/common/JsonEscape.h"
#include "core/options/internal/JsonText.h"

#include <QtTest>

#include <nlohmann/json.hpp>

#include <random>
#include <string>

using namespace gf;

namespace {

/// Decodes the escape at the start of `s` (s[0] is the backslash).
std::string decoded(const std::string& s, std::size_t* end = nullptr) {
    std::string out;
    const JsonEscapeResult r = decodeJsonEscape(s, 1, out);
    if (r.error != JsonEscapeError::None)
        throw std::runtime_error("rejected: " + s);
    if (end)
        *end = r.end;
    return out;
}

JsonEscapeResult errorOf(const std::string& s) {
    std::string out = "keep";
    const JsonEscapeResult r = decodeJsonEscape(s, 1, out);
    if (out != "keep")
        throw std::runtime_error("appended on an error: " + s);
    return r;
}

} // namespace

class TestJsonEscape : public QObject {
    Q_OBJECT
private slots:
    void simpleEscapes() {
        const std::pair<const char*, char> cases[] = {{"\\\"", '"'}, {"\\\\", '\\'}, {"\\/", '/'},
                                                      {"\\b", '\b'}, {"\\f", '\f'},  {"\\n", '\n'},
                                                      {"\\r", '\r'}, {"\\t", '\t'}};
        for (const auto& [text, ch] : cases) {
            std::size_t end = 0;
            QCOMPARE(decoded(std::string(text) + "tail", &end), std::string(1, ch));
            QCOMPARE(end, std::size_t(2));
        }
    }

    void unicodeEscapes() {
        std::size_t end = 0;
        QCOMPARE(decoded("\\u0041", &end), std::string("A"));
        QCOMPARE(end, std::size_t(6));
        QCOMPARE(decoded("\\u0000"), std::string(1, '\0'));
        QCOMPARE(decoded("\\u007f"), std::string("\x7f"));
        QCOMPARE(decoded("\\u0080"), std::string("\xc2\x80"));
        QCOMPARE(decoded("\\u00E9"), std::string("\xc3\xa9")); // é, upper-case digits
        QCOMPARE(decoded("\\u07ff"), std::string("\xdf\xbf"));
        QCOMPARE(decoded("\\u0800"), std::string("\xe0\xa0\x80"));
        QCOMPARE(decoded("\\u20aC"), std::string("\xe2\x82\xac")); // €, mixed case
        QCOMPARE(decoded("\\ud7ff"), std::string("\xed\x9f\xbf"));
        QCOMPARE(decoded("\\ue000"), std::string("\xee\x80\x80"));
        QCOMPARE(decoded("\\uffff"), std::string("\xef\xbf\xbf"));
        // Surrogate pairs: the first and last characters beyond the BMP and an emoji.
        QCOMPARE(decoded("\\ud800\\udc00", &end), std::string("\xf0\x90\x80\x80"));
        QCOMPARE(end, std::size_t(12));
        QCOMPARE(decoded("\\udbff\\udfff"), std::string("\xf4\x8f\xbf\xbf"));
        QCOMPARE(decoded("\\ud83d\\ude00"), std::string("\xf0\x9f\x98\x80"));
        // Two escapes side by side are two characters, the second left for the next call.
        QCOMPARE(decoded("\\u0041\\u0042", &end), std::string("A"));
        QCOMPARE(end, std::size_t(6));
    }

    void errorsAndWhereTheyAre() {
        using E = JsonEscapeError;
        auto check = [](const std::string& s, E e, std::size_t at) {
            const JsonEscapeResult r = errorOf(s);
            QVERIFY2(r.error == e, qPrintable(QString::fromStdString(s)));
            QCOMPARE(r.end, at);
        };
        check("\\", E::Unterminated, 1);
        check("\\x", E::BadLetter, 2);
        check("\\U0041", E::BadLetter, 2);
        check("\\\n", E::BadLetter, 2);
        check("\\u", E::HexUnterminated, 2);
        check("\\u12", E::HexUnterminated, 4);
        check("\\u12g4", E::HexDigit, 4);
        check("\\u 123", E::HexDigit, 2);
        check("\\ud800", E::HighWithoutLow, 6);
        check("\\ud800x", E::HighWithoutLow, 6);
        check("\\ud800\\", E::HighWithoutLow, 6);
        check("\\ud800\\n", E::HighWithoutLow, 6);
        check("\\ud800\\u", E::HexUnterminated, 8);
        check("\\ud800\\u12z4", E::HexDigit, 10);
        check("\\ud800\\u0041", E::BadLow, 12);
        check("\\udbff\\ud800", E::BadLow, 12);
        check("\\ud800\\ue000", E::BadLow, 12);
        check("\\udc00", E::LoneLow, 6);
        check("\\udfff\\udc00", E::LoneLow, 6);
    }

    void agreesWithNlohmann() {
        // Random strings of escapes, half of them surrogate pairs, some invalid: accepted exactly
        // when nlohmann::json accepts them, with the same bytes.
        std::mt19937 rng(11);
        const char hex[] = "0123456789abcdefABCDEF";
        int accepted = 0, rejected = 0;
        for (int trial = 0; trial < 20000; ++trial) {
            std::string body;
            const int n = 1 + int(rng() % 3);
            for (int k = 0; k < n; ++k) {
                const unsigned pick = rng() % 8;
                if (pick == 0) {
                    body += "\\n";
                } else if (pick < 4) { // a surrogate pair, sometimes broken
                    unsigned hi = 0xD800 + rng() % 0x400, lo = 0xDC00 + rng() % 0x400;
                    if (rng() % 10 == 0)
                        lo = rng() % 0x10000;
                    char buf[16];
                    std::snprintf(buf, sizeof buf, "\\u%04x\\u%04X", hi, lo);
                    body += buf;
                } else {
                    body += "\\u";
                    for (int d = 0; d < 4; ++d)
                        body += hex[rng() % (rng() % 50 == 0 ? 23 : 22)]; // rarely a '\0' digit
                }
            }
            std::string mine;
            bool ok = true;
            for (std::size_t i = 0; i < body.size() && ok;) {
                const JsonEscapeResult r = decodeJsonEscape(body, i + 1, mine);
                ok = r.error == JsonEscapeError::None;
                i = r.end;
            }
            std::string theirs;
            bool theirsOk = true;
            try {
                theirs = nlohmann::json::parse("\"" + body + "\"").get<std::string>();
            } catch (const nlohmann::json::exception&) {
                theirsOk = false;
            }
            QVERIFY2(ok == theirsOk, body.c_str());
            if (ok) {
                QVERIFY2(mine == theirs, body.c_str());
                ++accepted;
            } else {
                ++rejected;
            }
        }
        QVERIFY(accepted > 1000);
        QVERIFY(rejected > 1000);
    }

    /// The config reader keeps its messages and reports each at the same line and column.
    void configReaderMessages() {
        auto error = [](const std::string& text) {
            jsontext::Node n;
            jsontext::SyntaxError e;
            if (jsontext::parse(text, n, e))
                return std::string("accepted");
            return std::to_string(e.pos.line) + ":" + std::to_string(e.pos.column) + " " + e.what;
        };
        QCOMPARE(error("{\"a\": \"x\\q\"}"), std::string("1:11 invalid escape '\\q' in a string"));
        QCOMPARE(error("{\"a\": \"x\\\n\"}"), std::string("2:1 invalid escape '\\\n' in a string"));
        QCOMPARE(error("{\"a\": \"\\u12"), std::string("1:12 unterminated \\u escape"));
        QCOMPARE(error("{\"a\": \"\\u12x4\"}"),
                 std::string("1:12 a \\u escape needs four hexadecimal digits"));
        QCOMPARE(error("{\"a\": \"\\ud800x\"}"),
                 std::string("1:14 a \\u escape of a high surrogate must be followed by a low "
                             "surrogate"));
        QCOMPARE(error("{\"a\": \"\\ud800\\u0041\"}"),
                 std::string("1:20 invalid low surrogate in a \\u escape"));
        QCOMPARE(error("{\"a\": \"\\udc00\"}"),
                 std::string("1:14 a \\u escape of a lone low surrogate"));
        QCOMPARE(error("{\"a\": \"ab\\"), std::string("1:7 unterminated string"));
        // And decodes what it accepts, escapes among plain bytes.
        jsontext::Node n;
        jsontext::SyntaxError e;
        QVERIFY(jsontext::parse("\"a\\tb\\u00e9\\ud83d\\ude00c\"", n, e));
        QCOMPARE(jsontext::toJson(n).get<std::string>(), std::string("a\tb\xc3\xa9\xf0\x9f\x98\x80"
                                                                     "c"));
    }
};

QTEST_GUILESS_MAIN(TestJsonEscape)
#include "test_json_escape.moc"
