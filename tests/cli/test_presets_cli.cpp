// Presets, --set and config errors through the real graspforge binary: --list-presets, --preset
// NAME found in $GRASPFORGE_PRESET_DIR / the installed share folder / the source tree, a preset
// file used as --config, the order config < preset < --set, errors that name the --set, hostile
// config files that exit 2 with a message (never a signal), and a dataset whose exported config
// is resolved and resumes the run it came from.
#include <nlohmann/json.hpp>

#include <QtTest>

#include <fstream>
#include <sstream>

using nlohmann::json;

namespace {

struct Run {
    int code = -1;
    bool crashed = false;
    QString out, err;
};

Run runApp(const QString& app, const QStringList& args,
           const QMap<QString, QString>& extraEnv = {}) {
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove("DISPLAY");
    env.remove("WAYLAND_DISPLAY");
    env.remove("QT_QPA_PLATFORM");
    env.remove("GRASPFORGE_PRESET_DIR");
    for (auto it = extraEnv.begin(); it != extraEnv.end(); ++it)
        env.insert(it.key(), it.value());
    p.setProcessEnvironment(env);
    p.start(app, args);
    if (!p.waitForFinished(300000)) {
        p.kill();
        p.waitForFinished();
    }
    Run r;
    r.crashed = p.exitStatus() != QProcess::NormalExit;
    r.code = r.crashed ? -1 : p.exitCode();
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

Run runApp(const QStringList& args, const QMap<QString, QString>& extraEnv = {}) {
    return runApp(GF_APP_PATH, args, extraEnv);
}

std::string slurp(const QString& path) {
    std::ifstream in(path.toStdString(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void writeText(const QString& path, const std::string& text) {
    std::ofstream(path.toStdString(), std::ios::binary) << text;
}

/// Small and quick: the settings a test does not care about.
const QStringList kQuick = {"--set", "sampling.count=300", "--set", "render.views=2", "--quiet"};

} // namespace

class TestPresetsCli : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;

    json exportConfig(const QStringList& args, const QString& name) {
        const QString out = tmp_.path() + "/" + name;
        const Run r = runApp(QStringList{"--headless", "--output", out} + args + kQuick);
        if (r.code != 0)
            qWarning("%s", qPrintable(r.err));
        return r.code == 0 ? json::parse(slurp(out + "/dataset.json"))["config"] : json();
    }

private slots:
    void listPresets() {
        const Run r = runApp({"--list-presets"});
        QCOMPARE(r.code, 0);
        const QStringList lines = r.out.split('\n', Qt::SkipEmptyParts);
        const QStringList files =
            QDir(GF_SOURCE_DIR "/resources/presets").entryList({"*.json"}, QDir::Files, QDir::Name);
        QCOMPARE(lines.size(), files.size());
        for (int i = 0; i < files.size(); ++i)
            QVERIFY2(lines[i].startsWith(QFileInfo(files[i]).completeBaseName() + "  "),
                     qPrintable(lines[i]));
        QVERIFY2(r.out.contains("franka_panda  Franka Panda (0.08 m opening, 0.04 m fingers)\n"),
                 qPrintable(r.out));
        // The flag is in the help, which lists every flag from one table.
        const Run help = runApp({"--help"});
        QCOMPARE(help.code, 0);
        for (const char* flag : {"--preset NAME", "--set KEY=VALUE", "--list-presets"})
            QVERIFY2(help.out.contains(flag), flag);
    }

    void presetHeadlessEqualsPresetAsConfig() {
        const json viaPreset = exportConfig({"--preset", "franka_panda"}, "preset");
        QCOMPARE(viaPreset["gripper"]["parallel_jaw"]["max_width"].get<double>(), 0.08);
        QCOMPARE(viaPreset["gripper"]["parallel_jaw"]["jaw_depth"].get<double>(), 0.04);
        QCOMPARE(viaPreset["render"]["views"].get<int>(), 2);
        // A preset file is a config file: the same dataset, byte for byte.
        const json viaConfig = exportConfig(
            {"--config", GF_SOURCE_DIR "/resources/presets/franka_panda.json"}, "asconfig");
        QCOMPARE(viaConfig, viaPreset);
        QCOMPARE(slurp(tmp_.path() + "/asconfig/dataset.json"),
                 slurp(tmp_.path() + "/preset/dataset.json"));
        const json vacuum = exportConfig({"--preset", "vacuum_10mm"}, "vacuum");
        QCOMPARE(vacuum["gripper"]["type"].get<std::string>(), std::string("vacuum"));
        QCOMPARE(vacuum["gripper"]["vacuum"]["cup_radius"].get<double>(), 0.005);
    }

    void configThenPresetThenSet() {
        const QString cfg = tmp_.path() + "/order.json";
        writeText(cfg, "{\"gripper\": {\"parallel_jaw\": {\"max_width\": 0.05}},\n"
                       " \"render\": {\"noise\": \"gaussian\"}}");
        json c = exportConfig({"--config", cfg, "--preset", "franka_panda"}, "order1");
        QCOMPARE(c["gripper"]["parallel_jaw"]["max_width"].get<double>(), 0.08);    // preset wins
        QCOMPARE(c["render"]["noise"].get<std::string>(), std::string("gaussian")); // kept
        c = exportConfig({"--preset", "franka_panda", "--config", cfg, "--set",
                          "gripper.parallel_jaw.max_width=0.09", "--set", "render.noise=kinect"},
                         "order2");
        QCOMPARE(c["gripper"]["parallel_jaw"]["max_width"].get<double>(), 0.09); // --set last
        QCOMPARE(c["render"]["noise"].get<std::string>(), std::string("kinect"));
        QCOMPARE(c["render"]["views"].get<int>(), 2);
    }

    void setAndPresetErrors() {
        Run r = runApp({"--headless", "--set", "camera.fx=abc", "--output", tmp_.path() + "/e"});
        QCOMPARE(r.code, 2);
        QVERIFY2(
            r.err.contains(
                "graspforge: --set camera.fx=abc: \"camera.fx\" must be a number, got \"abc\""),
            qPrintable(r.err));
        r = runApp({"--headless", "--set", "gripper.tpye=vacuum", "--set", "camera.far=1e400",
                    "--set", "render.views=0", "--output", tmp_.path() + "/e"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("3 configuration errors:\n"
                                "  --set gripper.tpye=vacuum: unknown key \"gripper.tpye\"; did "
                                "you mean \"gripper.type\"?\n"
                                "  --set camera.far=1e400: \"camera.far\" = 1e400 is out of range "
                                "[0.01, 1000] m\n"
                                "  --set render.views=0: \"render.views\" = 0 is out of range [1, "
                                "100000]\n"),
                 qPrintable(r.err));
        r = runApp({"--headless", "--preset", "franka", "--output", tmp_.path() + "/e"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("unknown preset \"franka\"; did you mean \"franka_panda\"?"),
                 qPrintable(r.err));
        r = runApp({"--set", "render.views=2"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("--preset and --set apply to --headless runs"), qPrintable(r.err));
        QVERIFY(!QFile::exists(tmp_.path() + "/e/dataset.json"));
    }

    void presetFolders() {
        // $GRASPFORGE_PRESET_DIR comes first: its franka_panda hides the shipped one.
        const QString dir = tmp_.path() + "/mypresets";
        QDir().mkpath(dir);
        writeText(dir + "/franka_panda.json",
                  "{\"$name\": \"My Panda\", \"gripper.parallel_jaw.max_width\": 0.11}");
        writeText(dir + "/lab_cup.json",
                  "// comments are fine in presets too\n{\"$name\": \"Lab cup\", \"gripper\": "
                  "{\"type\": \"vacuum\"}}");
        const QMap<QString, QString> env{{"GRASPFORGE_PRESET_DIR", dir}};
        Run r = runApp({"--list-presets"}, env);
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.contains("franka_panda  My Panda\n") &&
                     r.out.contains("lab_cup       Lab cup\n") && r.out.contains("robotiq_3f  "),
                 qPrintable(r.out));
        r = runApp(QStringList{"--headless", "--preset", "franka_panda", "--output",
                               tmp_.path() + "/mine"} +
                       kQuick,
                   env);
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(json::parse(
                     slurp(tmp_.path() +
                           "/mine/dataset.json"))["config"]["gripper"]["parallel_jaw"]["max_width"]
                     .get<double>(),
                 0.11);
        // The installed layout: <prefix>/bin/graspforge finds <prefix>/share/graspforge/presets.
        const QString prefix = tmp_.path() + "/usr";
        QDir().mkpath(prefix + "/bin");
        QDir().mkpath(prefix + "/share/graspforge/presets");
        QVERIFY(QFile::copy(GF_APP_PATH, prefix + "/bin/graspforge"));
        writeText(prefix + "/share/graspforge/presets/installed.json",
                  "{\"$name\": \"Installed\"}");
        r = runApp(prefix + "/bin/graspforge", {"--list-presets"});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.contains("installed     Installed\n") && r.out.contains("franka_panda  "),
                 qPrintable(r.out));
        // An invalid preset file reports its own file and line.
        writeText(dir + "/broken.json", "{\n  \"$name\": \"Broken\",\n  \"gripper\": 3\n}");
        r = runApp({"--headless", "--preset", "broken", "--output", tmp_.path() + "/b"}, env);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(dir + "/broken.json:3: \"gripper\" must be a JSON object"),
                 qPrintable(r.err));
    }

    void hostileConfigFilesExitTwo() {
        const QString cfg = tmp_.path() + "/hostile.json";
        const std::vector<std::pair<std::string, QString>> cases = {
            {"{\"camera\": {\"far\": 1e400}}",
             "hostile.json:1: \"camera.far\" = 1e400 is out of range [0.01, 1000] m"},
            {std::string(100000, '[') + std::string(100000, ']'),
             "hostile.json:1:65: invalid JSON: nesting deeper than 64 levels"},
            {"{\"render\": {\"noise\": " + std::string(100000, '[') + std::string(100000, ']') +
                 "}}",
             "invalid JSON: nesting deeper than 64 levels"},
            {"{\"render\": {\"noise\": \"" + std::string(10 << 20, 'x') + "\"}}",
             "...\" (10485760 bytes)"},
            {"{\"" + std::string(1 << 20, 'k') + "\": 1}", "(1048576 bytes); graspforge"},
            {"{\n  \"sampling\": {\"count\": 5},\n  \"sampling\": {\"count\": 6}\n}",
             "hostile.json: 2 errors:\n"},
            {"{\n  \"sampling\": {\"count\": 5},\n  \"sampling.count\": 6\n}",
             "hostile.json:3: \"sampling.count\" is set twice (lines 2 and 3)"},
        };
        for (const auto& [text, expect] : cases) {
            writeText(cfg, text);
            const Run r = runApp({"--headless", "--config", cfg, "--output", tmp_.path() + "/h"});
            QVERIFY2(!r.crashed && r.code == 2, qPrintable(r.err.left(300)));
            QVERIFY2(r.err.contains(expect), qPrintable(r.err.left(500)));
            QVERIFY2(r.err.size() < 1200, qPrintable(r.err.left(300)));
        }
        QVERIFY(!QFile::exists(tmp_.path() + "/h/dataset.json"));
    }

    void exportedConfigIsResolvedAndResumes() {
        const QString out = tmp_.path() + "/resolved";
        Run r = runApp(QStringList{"--headless", "--output", out, "--set", "camera.width=320",
                                   "--set", "gripper.parallel_jaw.friction=0.4"} +
                       kQuick);
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json ds = json::parse(slurp(out + "/dataset.json"));
        QCOMPARE(ds["config"]["camera"]["cx"].get<double>(), 160.0);
        QCOMPARE(ds["config"]["camera"]["cy"].get<double>(), 240.0);
        QCOMPARE(ds["config"]["physics"]["friction"].get<double>(), 0.4);
        QCOMPARE(ds["config"]["camera"]["cx"], ds["camera"]["cx"]);
        // The exported config, fed back, is the same run: every object resumes.
        const QString cfg = tmp_.path() + "/exported.json";
        writeText(cfg, ds["config"].dump(2));
        r = runApp({"--headless", "--config", cfg, "--output", out, "--resume"});
        QVERIFY2(r.code == 0 && r.err.contains("(3 resumed)"), qPrintable(r.err));
        QCOMPARE(json::parse(slurp(out + "/dataset.json")), ds);
    }
};

QTEST_MAIN(TestPresetsCli)
#include "test_presets_cli.moc"
