// Hostile configs: a few hundred mutations of real config files (truncations, byte flips,
// inserted and deleted bytes, deep nesting, huge and tiny numbers, huge strings, invalid UTF-8,
// shuffled keys). Every one either loads or fails with a ConfigError whose message names the file
// and stays short; none crashes, hangs or throws anything else.
#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/options/Options.h"

#include <QtTest>

#include <fstream>
#include <sstream>

using namespace gf;
using nlohmann::json;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// The seeds: the documented default config, a preset, a small config with comments and dotted
/// keys.
std::vector<std::string> seeds() {
    return {documentedConfig(), slurp(GF_SOURCE_DIR "/resources/presets/robotiq_3f.json"),
            "// quick\n{\n  \"sampling\": {\"count\": 300, \"method\": \"random\"},\n"
            "  /* views */ \"render.views\": 3,\n  \"gripper\": {\"type\": \"vacuum\", "
            "\"vacuum.cup_radius\": 0.01},\n  \"metrics\": {\"enabled\": [\"epsilon\"]},\n"
            "  \"$comment\": \"x\"\n}\n"};
}

struct Mutator {
    Rng rng{20240601};

    std::size_t below(std::size_t n) { return n ? std::size_t(rng.next() % n) : 0; }

    /// Position of a random occurrence of `c` in `s`, or npos.
    std::size_t anyOf(const std::string& s, const char* chars) {
        std::vector<std::size_t> at;
        for (std::size_t i = 0; i < s.size(); ++i)
            if (std::strchr(chars, s[i]))
                at.push_back(i);
        return at.empty() ? std::string::npos : at[below(at.size())];
    }

    std::string mutate(std::string s, int kind) {
        static const char* numbers[] = {"1e400",
                                        "-1e400",
                                        "1e-400",
                                        "1e308",
                                        "-0",
                                        "0.0e0",
                                        "2e9",
                                        "-9223372036854775809",
                                        "18446744073709551616",
                                        "123456789012345678901234567890",
                                        "1.7976931348623157e309",
                                        "4.9e-325"};
        switch (kind) {
        case 0: // truncation
            return s.substr(0, below(s.size()));
        case 1: // byte flips
            for (std::size_t k = 0, n = 1 + below(8); k < n && !s.empty(); ++k)
                s[below(s.size())] = char(rng.next() & 0xFF);
            return s;
        case 2: { // inserted random bytes
            std::string junk;
            for (std::size_t k = 0, n = 1 + below(16); k < n; ++k)
                junk += char(rng.next() & 0xFF);
            return s.insert(below(s.size() + 1), junk);
        }
        case 3: { // deleted range
            const std::size_t a = below(s.size());
            return s.erase(a, below(64));
        }
        case 4: { // deep nesting at a value (arrays or objects), up to 100k levels
            const std::size_t at = anyOf(s, ":");
            const std::size_t depth = std::size_t(1) << (3 + below(14));
            const bool objects = rng.next() & 1;
            std::string open, close;
            for (std::size_t k = 0; k < depth; ++k) {
                open += objects ? "{\"a\":" : "[";
                close += objects ? "}" : "]";
            }
            if (at == std::string::npos)
                return open + "1" + close;
            const std::size_t end = s.find_first_of(",}\n", at + 1);
            return s.substr(0, at + 1) + open + "1" + close +
                   (end == std::string::npos ? "" : s.substr(end));
        }
        case 5: { // a number replaced by a huge, tiny or odd one
            const std::size_t at = anyOf(s, "0123456789");
            if (at == std::string::npos)
                return s;
            std::size_t b = at, e = at;
            while (b > 0 && std::strchr("0123456789.eE+-", s[b - 1]))
                --b;
            while (e < s.size() && std::strchr("0123456789.eE+-", s[e]))
                ++e;
            return s.substr(0, b) + numbers[below(std::size(numbers))] + s.substr(e);
        }
        case 6: { // a string value replaced by a huge one (up to 2 MB), maybe with bad bytes
            const std::size_t at = anyOf(s, ":");
            if (at == std::string::npos)
                return s;
            std::string big(std::size_t(1) << (4 + below(18)), char('a' + below(26)));
            if (rng.next() & 1)
                big[below(big.size())] = char(0x80 | (rng.next() & 0x7F));
            const std::size_t end = s.find_first_of(",}\n", at + 1);
            return s.substr(0, at + 1) + " \"" + big + "\"" +
                   (end == std::string::npos ? "" : s.substr(end));
        }
        case 7: { // a key replaced by a huge or strange one
            const std::size_t at = anyOf(s, "\"");
            if (at == std::string::npos)
                return s;
            static const char* keys[] = {
                "\\ud800", "\\u0000", "\xc0\x80", "\xed\xa0\x80", "\xf4\x90\x80\x80",
                "$x",      "//",      ".",        "..",           "a.b.c.d"};
            const std::string k = (rng.next() & 1) ? std::string(1 << (4 + below(17)), 'k')
                                                   : keys[below(std::size(keys))];
            return s.substr(0, at + 1) + k + s.substr(at + 1);
        }
        case 8: { // a slice duplicated (duplicate keys and groups)
            const std::size_t a = below(s.size()), n = below(200);
            return s.insert(below(s.size() + 1), s.substr(a, n));
        }
        default: { // comments opened or closed in the wrong place
            static const char* bits[] = {"/*", "*/", "//", "/", "\"", "\\", "\n", "\r", "\t"};
            return s.insert(below(s.size() + 1), bits[below(std::size(bits))]);
        }
        }
    }
};

/// Every line of a config error names the source and is short and printable.
void checkMessage(const std::string& msg, const std::string& input) {
    QVERIFY2(!msg.empty(), input.substr(0, 200).c_str());
    QVERIFY2(msg.rfind("job.json", 0) == 0, msg.substr(0, 300).c_str());
    std::istringstream lines(msg);
    std::string line;
    int count = 0;
    while (std::getline(lines, line)) {
        ++count;
        QVERIFY2(line.size() < 700, line.substr(0, 300).c_str());
        for (unsigned char c : line)
            QVERIFY2(c >= 0x20 && c != 0x7F, line.substr(0, 300).c_str());
    }
    QVERIFY(count <= 22); // header, 20 listed, "... and N more"
}

} // namespace

class TestConfigFuzz : public QObject {
    Q_OBJECT

private slots:
    void mutatedConfigsNeverCrash() {
        Mutator m;
        int loaded = 0, rejected = 0;
        const auto base = seeds();
        for (int round = 0; round < 450; ++round) {
            std::string text = base[std::size_t(round) % base.size()];
            // One to three mutations, the kinds in turn so that each is well represented.
            const int n = 1 + int(m.below(3));
            for (int k = 0; k < n; ++k)
                text = m.mutate(text, (round + k) % 10);
            try {
                parseConfigText(text, "job.json");
                ++loaded;
            } catch (const ConfigError& e) {
                checkMessage(e.what(), text);
                ++rejected;
            } catch (const std::exception& e) {
                QFAIL(qPrintable(QString("round %1: %2").arg(round).arg(e.what())));
            }
        }
        qInfo("%d mutated configs loaded, %d rejected with a message", loaded, rejected);
        QVERIFY(rejected > 300); // most mutations break something...
        QVERIFY(loaded > 10);    // ...and some are harmless (a comment, a valid number)
    }

    void hostileJsonValuesInCode() {
        // configFromJson / validateOption take JSON built in code (the GUI's presets): a
        // 100k-deep value or an infinity must be a ConfigError with a short message too.
        json deep = 1;
        for (int i = 0; i < 100000; ++i)
            deep = json::array({std::move(deep)});
        for (const json& bad : {json{{"render", {{"noise", deep}}}},
                                json{{"camera", {{"fx", std::numeric_limits<double>::infinity()}}}},
                                json{{"sampling", deep}}, deep}) {
            try {
                configFromJson(bad, Config(), "preset x");
                QFAIL("accepted");
            } catch (const ConfigError& e) {
                const std::string msg = e.what();
                QVERIFY2(msg.rfind("preset x: ", 0) == 0 && msg.size() < 300, msg.c_str());
            }
        }
        QVERIFY_THROWS_EXCEPTION(ConfigError, validateOption(*findOption("render.noise"), deep));
    }
};

QTEST_APPLESS_MAIN(TestConfigFuzz)
#include "test_config_fuzz.moc"
