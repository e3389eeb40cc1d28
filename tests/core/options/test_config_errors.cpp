// Config errors, one row per error class: the exact message with the file and the line of the
// key that caused it; every error of a file at once; hostile values quoted briefly; --set
// assignments; the resolved config; presets as config files.
#include "core/common/Error.h"
#include "core/options/Options.h"
#include "core/options/Presets.h"
#include "core/physics/Physics.h"

#include <QtTest>

#include <fstream>

using namespace gf;
using nlohmann::json;

namespace {

QString errorOf(const std::string& text) {
    try {
        parseConfigText(text, "job.json");
    } catch (const ConfigError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

QString errorOfLayers(const std::string& text, const std::vector<std::string>& sets) {
    try {
        ConfigLoader loader;
        loader.addText(text, "job.json");
        for (const auto& s : sets)
            loader.addAssignment(s, "--set " + s);
        loader.finish();
    } catch (const ConfigError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

void writeText(const QString& path, const std::string& text) {
    std::ofstream(path.toStdString(), std::ios::binary) << text;
}

} // namespace

class TestConfigErrors : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;

private slots:
    void exactMessages_data() {
        QTest::addColumn<QByteArray>("text"); // bytes: invalid UTF-8 must reach the parser
        QTest::addColumn<QString>("message");
        auto row = [](const char* name, const std::string& text, const std::string& msg) {
            QTest::newRow(name) << QByteArray::fromStdString(text) << QString::fromStdString(msg);
        };
        // Unknown keys, with the line of the key itself.
        row("unknown nested key", "{\n  \"sampling\": {\n    \"cout\": 10\n  }\n}\n",
            "job.json:3: unknown key \"sampling.cout\"; did you mean \"sampling.count\"?");
        row("unknown dotted key",
            "{\n  \"render\": {},\n  \"gripper.parallel_jaw.max_widht\": 1\n}",
            "job.json:3: unknown key \"gripper.parallel_jaw.max_widht\"; did you mean "
            "\"gripper.parallel_jaw.max_width\"?");
        row("unknown key, nothing close", "{\n\n  \"zz\": 1\n}",
            "job.json:3: unknown key \"zz\"; graspforge --print-default-config lists every key");
        row("key named in an earlier comment",
            "// \"sampling\": {\"count\": 5} is the quick setting\n{\n  /* \"count\" */\n"
            "  \"sampling\": {\n    \"count\": 0\n  }\n}",
            "job.json:5: \"sampling.count\" = 0 is out of range [1, 1000000]");
        row("key after a nested group",
            "{\n  \"render\": {\n    \"views\": 3\n  },\n  \"sampling\": {\n    \"views\": 3\n  "
            "}\n}",
            "job.json:6: unknown key \"sampling.views\"; did you mean \"render.views\"?");
        row("dotted leaf inside a group",
            "{\n  \"gripper\": {\n    \"type\": \"vacuum\",\n    \"vacuum.cup_radius\": 2\n  }\n}",
            "job.json:4: \"gripper.vacuum.cup_radius\" = 2 is out of range [0.0005, 0.5] m");
        // Values.
        row("wrong type", "{\"export\": {\n  \"png\": 1}}",
            "job.json:2: \"export.png\" must be true or false, got 1");
        row("enum with suggestion", "{\"sampling\": {\"method\": \"poison\"}}",
            "job.json:1: \"sampling.method\" must be one of random, poisson, curvature, got "
            "\"poison\" (did you mean \"poisson\"?)");
        row("group that is not an object", "{\n  \"sampling\": 3\n}",
            "job.json:2: \"sampling\" must be a JSON object (the group \"Surface sampling\"), "
            "got 3");
        row("huge number", "{\n  \"camera\": {\"far\": 1e400}\n}",
            "job.json:2: \"camera.far\" = 1e400 is out of range [0.01, 1000] m");
        row("huge negative integer", "{\"sampling\": {\n\n\"count\": -1e400}}",
            "job.json:3: \"sampling.count\" = -1e400 is out of range [1, 1000000]");
        row("huge number in a list", "{\"metrics\": {\"enabled\": [1e400]}}",
            "job.json:1: \"metrics.enabled\" entries must be strings, got 1e400");
        row("tiny number is zero", "{\"render\": {\"gaussian_sigma\": 1e-400, \"views\": 0}}",
            "job.json:1: \"render.views\" = 0 is out of range [1, 100000]");
        row("integer beyond 64 bits", "{\"sampling\": {\"seed\": 123456789012345678901234}}",
            "job.json:1: \"sampling.seed\" = 123456789012345678901234 is out of range [0, "
            "9.00719925474e+15]");
        // The top level.
        row("top level not an object", "// job\n\n[1, 2]\n",
            "job.json:3: the config must be a JSON object ({ \"key\": value, ... }), got [1, 2]");
        row("old preset layout", "{\n  \"name\": \"x\",\n  \"config\": {\"sampling\": {}}\n}",
            "job.json:1: a preset in the old {\"name\": ..., \"config\": {...}} layout; presets "
            "are config files now: move the keys of \"config\" to the top level and \"name\" to "
            "\"$name\"");
        // Duplicates name both lines, whatever the order and spelling.
        row("duplicate key", "{\n  \"sampling\": {\n    \"count\": 10,\n    \"count\": 20\n  }\n}",
            "job.json:4: \"sampling.count\" is set twice (lines 3 and 4); keep one (a dotted and "
            "a nested key name the same setting)");
        row("dotted then nested",
            "{\n  \"sampling.count\": 10,\n  \"sampling\": {\n    \"count\": "
            "20\n  }\n}",
            "job.json:4: \"sampling.count\" is set twice (lines 2 and 4); keep one (a dotted and "
            "a nested key name the same setting)");
        row("nested then dotted",
            "{\n  \"sampling\": {\n    \"count\": 20\n  },\n  "
            "\"sampling.count\": 10\n}",
            "job.json:5: \"sampling.count\" is set twice (lines 3 and 5); keep one (a dotted and "
            "a nested key name the same setting)");
        row("dotted leaf in group and full dotted key",
            "{\n  \"gripper\": {\"parallel_jaw.max_width\": 0.05},\n"
            "  \"gripper.parallel_jaw.max_width\": 0.06\n}",
            "job.json:3: \"gripper.parallel_jaw.max_width\" is set twice (lines 2 and 3); keep one "
            "(a dotted and a nested key name the same setting)");
        row("duplicated group",
            "{\n  \"sampling\": {\"count\": 10},\n  \"render\": {\"views\": 2},\n  \"sampling\": "
            "{\"method\": \"random\"}\n}",
            "job.json:4: the group \"sampling\" appears twice (lines 2 and 4); merge them into "
            "one");
        // Cross-field checks carry the line of the key that was set.
        row("min above max width",
            "{\n  \"gripper\": {\n    \"parallel_jaw\": {\n      "
            "\"min_width\": 0.08\n    }\n  }\n}",
            "job.json:4: \"gripper.parallel_jaw.min_width\" (0.08) must not exceed "
            "\"gripper.parallel_jaw.max_width\" (0.07)");
        row("min above max width, both set",
            "{\"gripper.parallel_jaw.max_width\": 0.05,\n\"gripper.parallel_jaw.min_width\": 0.06}",
            "job.json:2: \"gripper.parallel_jaw.min_width\" (0.06) must not exceed "
            "\"gripper.parallel_jaw.max_width\" (0.05)");
        row("radius min above max", "{\"render\": {\n  \"radius_max\": 0.3}}",
            "job.json:2: \"render.radius_min\" (0.35) must not exceed \"render.radius_max\" (0.3)");
        row("near beyond far",
            "{\n  \"render\": {\"radius_min\": 0.1, \"radius_max\": 0.2},\n  \"camera\": {\n    "
            "\"near\": 0.15,\n    \"far\": 0.12\n  }\n}",
            "job.json:4: \"camera.near\" (0.15) must be less than \"camera.far\" (0.12)");
        row("no image format", "{\n  \"export\": {\n    \"png\": false\n  }\n}",
            "job.json:3: at least one of \"export.png\" and \"export.exr\" must be true");
        row("empty modes",
            "{\n  \"gripper\": {\n    \"parallel_jaw\": {\n      \"modes\": []\n   "
            " }\n  }\n}",
            "job.json:4: \"gripper.parallel_jaw.modes\" must name at least one mode");
        // Settings that make the output meaningless.
        row("depth scale too fine for the far plane", "{\n  \"export\": {\"depth_scale\": 1e-6}\n}",
            "job.json:2: \"export.depth_scale\" = 1e-06 m: a 16-bit PNG then holds depths up to "
            "65535 x 1e-06 = 0.0655 m, less than \"camera.far\" = 3 m (farther pixels would clip "
            "to 65535); use a depth_scale of at least 4.58e-05 or a smaller camera.far");
        row("near beyond every camera", "{\n  \"camera\": {\n    \"near\": 0.7\n  }\n}",
            "job.json:3: \"camera.near\" = 0.7 m is not nearer than the farthest camera distance "
            "\"render.radius_max\" = 0.6 m: every view would clip the object's centre");
        row("far before every camera", "{\"camera\": {\"near\": 0.01,\n \"far\": 0.2}}",
            "job.json:2: \"camera.far\" = 0.2 m is not farther than the nearest camera distance "
            "\"render.radius_min\" = 0.35 m: every view would lose the object's centre");
        row("principal point outside the image",
            "{\"camera\": {\n  \"width\": 64,\n  \"height\": 48,\n  \"cx\": 5000}}",
            "job.json:4: \"camera.cx\" = 5000 px lies outside the image [0, 64] px "
            "(\"camera.width\" = 64); -1 puts it at the centre");
        row("principal point outside a shrunk image",
            "{\"camera\": {\"cy\": 300,\n\"height\": 64}}",
            "job.json:1: \"camera.cy\" = 300 px lies outside the image [0, 64] px "
            "(\"camera.height\" = 64); -1 puts it at the centre");
        // Syntax errors: line and column, nothing applied.
        row("trailing comma", "{\n  \"sampling\": {\n    \"count\": 10,\n  }\n}\n",
            "job.json:4:3: invalid JSON: unexpected '}'; expected a key in double quotes");
        row("unterminated comment", "{\"sampling\": {}\n/* note",
            "job.json:2:1: invalid JSON: unterminated /* comment");
        row("unterminated string", "{\n \"sampling",
            "job.json:2:2: invalid JSON: unterminated string");
        row("invalid UTF-8", "{\"render\": {\"noise\": \"\xff\"}}",
            "job.json:1:23: invalid JSON: invalid UTF-8 in a string");
        row("control character", "{\"a\": \"x\ty\"}",
            "job.json:1:9: invalid JSON: control character in a string (write it as an escape, "
            "e.g. \\n)");
        row("deep value",
            "{\n  \"render\": {\"noise\": " + std::string(100000, '[') + std::string(100000, ']') +
                "}}",
            "job.json:2:85: invalid JSON: nesting deeper than 64 levels");
        row("deep top level", std::string(100000, '[') + std::string(100000, ']'),
            "job.json:1:65: invalid JSON: nesting deeper than 64 levels");
        row("empty file", "// only a comment\n",
            "job.json:2:1: invalid JSON: unexpected end of the file; expected a value");
        row("text after the value", "{}\n{}",
            "job.json:2:1: invalid JSON: unexpected text after "
            "the end of the JSON value");
    }

    void exactMessages() {
        QFETCH(QByteArray, text);
        QFETCH(QString, message);
        QCOMPARE(errorOf(text.toStdString()), message);
    }

    void everyErrorAtOnce() {
        const std::string text = "{\n"
                                 "  \"sampling\": {\"count\": 0, \"cout\": 3},\n"
                                 "  \"camera\": {\n"
                                 "    \"far\": 1e400\n"
                                 "  },\n"
                                 "  \"export\": {\"png\": false}\n"
                                 "}\n";
        QCOMPARE(errorOf(text),
                 QString("job.json: 4 errors:\n"
                         "  job.json:2: \"sampling.count\" = 0 is out of range [1, 1000000]\n"
                         "  job.json:2: unknown key \"sampling.cout\"; did you mean "
                         "\"sampling.count\"?\n"
                         "  job.json:4: \"camera.far\" = 1e400 is out of range [0.01, 1000] m\n"
                         "  job.json:6: at least one of \"export.png\" and \"export.exr\" must be "
                         "true"));
    }

    void manyErrorsAreCounted() {
        std::string text = "{";
        for (int i = 0; i < 30; ++i)
            text += std::string(i ? "," : "") + "\n\"unknown_" + std::to_string(i) + "\": 1";
        text += "}";
        const QString e = errorOf(text);
        QVERIFY2(e.startsWith("job.json: 30 errors:\n  job.json:2: unknown key \"unknown_0\""),
                 qPrintable(e));
        QCOMPARE(e.count('\n'), 21); // 20 listed and the rest counted
        QVERIFY2(e.endsWith("\n  ... and 10 more"), qPrintable(e));
        // 100k unknown keys: counted, only the listed ones get a "did you mean" search.
        std::string many = "{";
        for (int i = 0; i < 100000; ++i)
            many += std::string(i ? "," : "") + "\"max_widht_" + std::to_string(i) + "\": 1";
        const QString m = errorOf(many + "}");
        QVERIFY2(m.startsWith("job.json: 100000 errors:\n") && m.endsWith("... and 99980 more"),
                 qPrintable(m.left(200)));
        // More values than a config could hold are refused while parsing.
        std::string arr = "{\"metrics\": {\"enabled\": [";
        for (int i = 0; i < 300000; ++i)
            arr += i ? ",0" : "0";
        QVERIFY2(errorOf(arr + "]}}")
                     .endsWith("invalid JSON: more than 262144 values; not a "
                               "config file"),
                 qPrintable(errorOf(arr + "]}}")));
    }

    void hugeValuesAreQuotedBriefly() {
        const std::string big(10 << 20, 'a');
        const QString e = errorOf("{\"render\": {\"noise\": \"" + big + "\"}}");
        QVERIFY2(e.size() < 300, qPrintable(e.left(300)));
        QVERIFY2(e.startsWith("job.json:1: \"render.noise\" must be one of none, gaussian, "
                              "kinect, got \"aaaa"),
                 qPrintable(e));
        QVERIFY2(e.endsWith("...\" (10485760 bytes)"), qPrintable(e));
        // A 1 MB unknown key: reported without comparing it with every key (no suggestion).
        const QString k = errorOf("{\"" + std::string(1 << 20, 'k') + "\": 1}");
        QVERIFY2(k.size() < 300, qPrintable(k.left(300)));
        QVERIFY2(k.startsWith("job.json:1: unknown key \"kkkk") &&
                     k.contains("...\" (1048576 bytes); graspforge --print-default-config"),
                 qPrintable(k));
        // A huge array value: its source is quoted, cut.
        std::string arr = "[";
        for (int i = 0; i < 100000; ++i)
            arr += std::string(i ? "," : "") + "1";
        const QString a = errorOf("{\"camera\": {\"fx\": " + arr + "]}}");
        QVERIFY2(a.size() < 300 && a.startsWith("job.json:1: \"camera.fx\" must be a number, got "
                                                "[1,1,1,"),
                 qPrintable(a.left(300)));
        // Binary in a key (valid UTF-8 control characters) is escaped, not printed raw.
        const QString c = errorOf("{\"a\\u0007\\u001b[31m\": 1}");
        QVERIFY2(c.contains("unknown key \"a\\u0007\\u001b[31m\""), qPrintable(c));
    }

    void setAssignments() {
        // Applied after the file, validated like config keys, errors name the --set.
        ConfigLoader loader;
        loader.addText("{\"render\": {\"views\": 4, \"noise\": \"none\"}}", "job.json");
        loader.addAssignment("render.views=7", "--set render.views=7");
        loader.addAssignment("render.noise=kinect", "--set render.noise=kinect"); // plain text
        loader.addAssignment("metrics.enabled=epsilon, com_distance", "--set m");
        loader.addAssignment("gripper.parallel_jaw.modes=[\"squeeze\", \"expand\"]", "--set x");
        loader.addAssignment("export.exr=true", "--set e");
        const Config c = loader.finish();
        QCOMPARE(c.render.views, 7);
        QCOMPARE(c.render.noise, std::string("kinect"));
        QCOMPARE(c.metrics.enabled, (std::vector<std::string>{"epsilon", "com_distance"}));
        QCOMPARE(c.gripper.parallel_jaw.modes, (std::vector<std::string>{"squeeze", "expand"}));
        QVERIFY(c.export_.exr);

        QCOMPARE(errorOfLayers("{}", {"camera.fx=abc"}),
                 QString("--set camera.fx=abc: \"camera.fx\" must be a number, got \"abc\""));
        QCOMPARE(errorOfLayers("{}", {"camera.fx"}),
                 QString("--set camera.fx: expects key=value, got \"camera.fx\""));
        QCOMPARE(errorOfLayers("{}", {"gripper=1"}),
                 QString("--set gripper=1: \"gripper\" is a group of settings; set one of its "
                         "keys, e.g. \"gripper.type\""));
        QCOMPARE(errorOfLayers("{}", {"gripper.tpye=vacuum"}),
                 QString("--set gripper.tpye=vacuum: unknown key \"gripper.tpye\"; did you mean "
                         "\"gripper.type\"?"));
        QCOMPARE(errorOfLayers("{}", {"camera.far=1e400"}),
                 QString("--set camera.far=1e400: \"camera.far\" = 1e400 is out of range [0.01, "
                         "1000] m"));
        // Cross-field checks see the final config and name the layer that set the key.
        QCOMPARE(errorOfLayers("{\"camera\": {\n\"near\": 0.5}}", {"camera.far=0.3"}),
                 QString("2 configuration errors:\n"
                         "  job.json:2: \"camera.near\" (0.5) must be less than \"camera.far\" "
                         "(0.3)\n"
                         "  --set camera.far=0.3: \"camera.far\" = 0.3 m is not farther than the "
                         "nearest camera distance \"render.radius_min\" = 0.35 m: every view "
                         "would lose the object's centre"));
        // A --set can repair what the file got wrong in combination.
        QVERIFY(errorOfLayers("{\"gripper\": {\"parallel_jaw\": {\"min_width\": 0.08}}}",
                              {"gripper.parallel_jaw.max_width=0.1"})
                    .isEmpty());
    }

    void resolvedConfigHasNoDerivedDefaults() {
        Config c;
        c.camera.width = 100;
        c.camera.height = 60;
        const Config r = resolvedConfig(c);
        QCOMPARE(r.camera.cx, 50.0);
        QCOMPARE(r.camera.cy, 30.0);
        QCOMPARE(r.physics.friction, c.gripper.parallel_jaw.friction);
        // The resolved friction is the one the physics trials use, for every gripper.
        for (const char* g : {"parallel_jaw", "vacuum", "three_finger"}) {
            Config x;
            x.gripper.type = g;
            x.gripper.parallel_jaw.friction = 0.3;
            x.gripper.three_finger.friction = 0.7;
            QCOMPARE(resolvedConfig(x).physics.friction, trialFriction(x, g));
        }
        // Explicit values stay; resolving twice changes nothing.
        c.camera.cx = 12.5;
        c.physics.friction = 0.9;
        QCOMPARE(resolvedConfig(c).camera.cx, 12.5);
        QCOMPARE(resolvedConfig(c).physics.friction, 0.9);
        QVERIFY(resolvedConfig(resolvedConfig(Config())) == resolvedConfig(Config()));
        // The resolved config loads back and hashes like the config it came from.
        const Config back = configFromJson(configToJson(resolvedConfig(Config())));
        QCOMPARE(configHash(back), configHash(Config()));
        QCOMPARE(configHash(back, Stage::Render), configHash(Config(), Stage::Render));
        // ... while a real change of a derived option still changes the hash.
        Config moved;
        moved.camera.cx = 100;
        QVERIFY(configHash(moved) != configHash(Config()));
    }

    void shippedPresetsAreConfigFiles() {
        const auto presets = listPresets({GF_SOURCE_DIR "/resources/presets"});
        QCOMPARE(presets.size(), std::size_t(6));
        for (const auto& p : presets) {
            QVERIFY2(!p.title.empty(), p.name.c_str());
            const Config c = loadConfigFile(p.file); // throws on any problem
            QVERIFY2(!(c == Config()) || p.name == "paper", p.name.c_str());
        }
        QCOMPARE(findPreset("franka_panda", {GF_SOURCE_DIR "/resources/presets"}).title,
                 std::string("Franka Panda (0.08 m opening, 0.04 m fingers)"));
        QCOMPARE(loadConfigFile(GF_SOURCE_DIR "/resources/presets/franka_panda.json")
                     .gripper.parallel_jaw.max_width,
                 0.08);
    }

    void presetFoldersInOrder() {
        QVERIFY(tmp_.isValid());
        const QString a = tmp_.path() + "/a", b = tmp_.path() + "/b";
        QDir().mkpath(a);
        QDir().mkpath(b);
        writeText(a + "/mine.json", "{\"$name\": \"Mine A\", \"render\": {\"views\": 2}}");
        writeText(b + "/mine.json", "{\"$name\": \"Mine B\"}");
        writeText(b + "/other.json", "{\"$name\": \"Other\"}");
        writeText(b + "/broken.json", "{\"$name\": ");
        writeText(b + "/notes.txt", "not a preset");
        const std::vector<std::filesystem::path> dirs = {(tmp_.path() + "/missing").toStdString(),
                                                         a.toStdString(), b.toStdString()};
        const auto all = listPresets(dirs);
        QCOMPARE(all.size(), std::size_t(3));
        QCOMPARE(all[0].name, std::string("broken"));
        QVERIFY(all[0].title.rfind("(unreadable", 0) == 0);
        QCOMPARE(all[1].title, std::string("Mine A")); // the earlier folder wins
        QCOMPARE(all[2].name, std::string("other"));
        try {
            findPreset("mine_", dirs);
            QFAIL("no error");
        } catch (const ConfigError& e) {
            const QString m = QString::fromStdString(e.what());
            QVERIFY2(m.startsWith("unknown preset \"mine_\"; did you mean \"mine\"? (available: "
                                  "broken, mine, other; searched "),
                     qPrintable(m));
        }
    }

    void configFileThatIsNoFile() {
        const auto err = [](const std::string& path) {
            try {
                loadConfigFile(path);
            } catch (const ConfigError& e) {
                return QString::fromStdString(e.what());
            }
            return QString();
        };
        QCOMPARE(
            err(tmp_.path().toStdString()),
            QString::fromStdString(tmp_.path().toStdString() + ": is a folder, not a config file"));
        QCOMPARE(err("/nonexistent/job.json"),
                 QString("/nonexistent/job.json: cannot open config file (No such file or "
                         "directory)"));
        QCOMPARE(err("/dev/zero"), QString("/dev/zero: is larger than 64 MB; not a config file"));
    }
};

QTEST_APPLESS_MAIN(TestConfigErrors)
#include "test_config_errors.moc"
