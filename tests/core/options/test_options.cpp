// The options schema: one declaration drives the struct, validation, the documented config and
// the JSON schema. Error messages must name the key, the line and what was expected.
#include "core/common/Error.h"
#include "core/options/Options.h"

#include <QtTest>

#include <set>

using namespace gf;

class TestOptions : public QObject {
    Q_OBJECT

    static QString errorOf(const std::string& text) {
        try {
            parseConfigText(text, "job.json");
        } catch (const ConfigError& e) {
            return QString::fromStdString(e.what());
        }
        return {};
    }

private slots:
    void defaultsMatchThePaper() {
        const Config c;
        QCOMPARE(c.sampling.method, std::string("poisson"));
        QCOMPARE(c.sampling.count, 1000);
        QCOMPARE(c.render.views, 10);
        QCOMPARE(c.gripper.type, std::string("parallel_jaw"));
        QCOMPARE(c.gripper.parallel_jaw.max_width, 0.07);
        QCOMPARE(c.gripper.parallel_jaw.jaw_depth, 0.05);
        QCOMPARE(c.gripper.parallel_jaw.max_normal_angle, 15.0);
        QCOMPARE(c.gripper.parallel_jaw.max_axis_angle, 15.0);
        QCOMPARE(c.gripper.parallel_jaw.friction, 0.5);
        QCOMPARE(c.gripper.parallel_jaw.modes, std::vector<std::string>{"squeeze"});
        QCOMPARE(c.export_.depth_scale, 0.0001);
        QCOMPARE(c.metrics.enabled.size(),
                 std::size_t(7)); // every metric; each gripper uses its own
    }

    void tableCoversEveryKeyOnce() {
        std::set<std::string> keys;
        for (const auto& o : optionTable()) {
            QVERIFY2(keys.insert(o.key).second, o.key.c_str());
            QVERIFY(!o.description.empty());
            QVERIFY(o.key.find("export_") == std::string::npos);
        }
        QVERIFY(findOption("export.png"));
        QVERIFY(findOption("gripper.parallel_jaw.max_width"));
        QVERIFY(!findOption("gripper.parallel_jaw"));
    }

    void jsonRoundTrip() {
        Config c;
        c.sampling.count = 1234;
        c.gripper.parallel_jaw.modes = {"squeeze", "expand"};
        c.render.noise = "kinect";
        c.export_.exr = true;
        const Config back = configFromJson(configToJson(c));
        QVERIFY(back == c);
        QCOMPARE(configToJson(c)["export"]["exr"].get<bool>(), true);
    }

    void documentedConfigLoadsBack() {
        Config c;
        c.sampling.count = 77;
        const std::string text = documentedConfig(c);
        QVERIFY(text.find("// Maximum jaw opening") != std::string::npos);
        const Config back = parseConfigText(text, "doc");
        QVERIFY(back == c);
    }

    void partialAndDottedKeys() {
        const Config c = parseConfigText(
            R"({"sampling": {"count": 50}, "gripper.parallel_jaw.max_width": 0.05})", "j");
        QCOMPARE(c.sampling.count, 50);
        QCOMPARE(c.gripper.parallel_jaw.max_width, 0.05);
        QCOMPARE(c.render.views, 10); // untouched default
    }

    void unknownKeyNamesClosestAndLine() {
        const QString e = errorOf("{\n  \"sampling\": {\n    \"cout\": 10\n  }\n}\n");
        QVERIFY2(e.contains("job.json:3"), qPrintable(e));
        QVERIFY2(e.contains("sampling.cout"), qPrintable(e));
        QVERIFY2(e.contains("did you mean \"sampling.count\""), qPrintable(e));
        const QString e2 = errorOf(R"({"gripper": {"parallel_jaw": {"max_widht": 0.1}}})");
        QVERIFY2(e2.contains("gripper.parallel_jaw.max_width"), qPrintable(e2));
    }

    void outOfRangeGivesRange() {
        const QString e = errorOf(R"({"sampling": {"count": 0}})");
        QVERIFY2(e.contains("out of range [1, 1000000]"), qPrintable(e));
        const QString a = errorOf(R"({"gripper": {"parallel_jaw": {"max_normal_angle": 120}}})");
        QVERIFY2(a.contains("[0, 90] deg"), qPrintable(a));
    }

    void wrongTypes() {
        QVERIFY(errorOf(R"({"sampling": {"count": 2.5}})").contains("must be an integer"));
        QVERIFY(errorOf(R"({"sampling": {"count": "ten"}})").contains("must be an integer"));
        QVERIFY(errorOf(R"({"export": {"png": 1}})").contains("true or false"));
        const QString en = errorOf(R"({"sampling": {"method": "poison"}})");
        QVERIFY2(en.contains("did you mean \"poisson\""), qPrintable(en));
        const QString li = errorOf(R"({"metrics": {"enabled": ["epsilon", "epsilonn"]}})");
        QVERIFY2(li.contains("epsilonn"), qPrintable(li));
        QVERIFY(errorOf(R"({"metrics": {"enabled": ["epsilon", "epsilon"]}})").contains("twice"));
        QVERIFY(errorOf(R"({"sampling": 3})").contains("must be a JSON object"));
    }

    void syntaxErrorHasLineAndColumn() {
        const QString e = errorOf("{\n  \"sampling\": {\n    \"count\": 10,\n  }\n}\n");
        QVERIFY2(e.startsWith("job.json:4:"), qPrintable(e));
        QVERIFY2(e.contains("invalid JSON"), qPrintable(e));
    }

    void crossFieldChecks() {
        QVERIFY(errorOf(R"({"gripper": {"parallel_jaw": {"min_width": 0.08}}})")
                    .contains("must not exceed"));
        QVERIFY(errorOf(R"({"render": {"radius_min": 0.7}})").contains("radius_max"));
        QVERIFY(
            errorOf(R"({"gripper": {"parallel_jaw": {"modes": []}}})").contains("at least one"));
        QVERIFY(errorOf(R"({"export": {"png": false}})").contains("export.exr"));
    }

    void commentsAndSchemaKeysAllowed() {
        const Config c = parseConfigText(
            "// header\n{ \"$schema\": \"x\", /* inline */ \"sampling\": {\"count\": 5}}", "j");
        QCOMPARE(c.sampling.count, 5);
    }

    void missingFile() {
        try {
            loadConfigFile("/nonexistent/job.json");
            QFAIL("no error");
        } catch (const ConfigError& e) {
            QVERIFY(std::string(e.what()).find("/nonexistent/job.json") != std::string::npos);
        }
    }

    void schemaDescribesEveryOption() {
        const auto s = configSchema();
        const auto& pj = s["properties"]["gripper"]["properties"]["parallel_jaw"]["properties"];
        QCOMPARE(pj["max_width"]["maximum"].get<double>(), 2.0);
        QCOMPARE(pj["max_width"]["x-unit"].get<std::string>(), std::string("m"));
        QCOMPARE(s["properties"]["sampling"]["properties"]["method"]["enum"].size(),
                 std::size_t(3));
        QCOMPARE(s["properties"]["export"]["properties"]["png"]["type"].get<std::string>(),
                 std::string("boolean"));
    }

    void hashDependsOnlyOnPrefixes() {
        Config a, b;
        b.render.views = 3;
        QCOMPARE(configHash(a, {"sampling."}), configHash(b, {"sampling."}));
        QVERIFY(configHash(a, {"render."}) != configHash(b, {"render."}));
        QVERIFY(configHash(a) != configHash(b));
    }

    void editDistanceBasics() {
        QCOMPARE(editDistance("kitten", "sitting"), std::size_t(3));
        QCOMPARE(editDistance("", "abc"), std::size_t(3));
    }
};

QTEST_APPLESS_MAIN(TestOptions)
#include "test_options.moc"
