// The Debian package: cpack builds graspforge_<version>_<arch>.deb from this build tree; its
// control fields, Depends (checked against what the installed binary links), contents and
// permissions; lintian reports no error; the desktop entry validates; and the binary unpacked
// into a scratch root runs headless on the demo shapes with no display and no library path,
// with its man page, completion and presets where the system looks for them.
#include <nlohmann/json.hpp>

#include <QtTest>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

using nlohmann::json;

namespace {

struct Run {
    int code = -1;
    QString out, err;
};

/// The environment of a user's shell: no library path, no display, no Qt platform.
QProcessEnvironment cleanEnvironment() {
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    for (const char* v : {"LD_LIBRARY_PATH", "LD_PRELOAD", "DISPLAY", "WAYLAND_DISPLAY",
                          "QT_QPA_PLATFORM", "QT_PLUGIN_PATH", "GRASPFORGE_PRESET_DIR"})
        env.remove(v);
    return env;
}

Run run(const QString& program, const QStringList& args,
        const QProcessEnvironment& env = cleanEnvironment(), const QString& cwd = QString(),
        int timeoutMs = 900000) {
    QProcess p;
    p.setProcessEnvironment(env);
    if (!cwd.isEmpty())
        p.setWorkingDirectory(cwd);
    p.start(program, args);
    if (!p.waitForFinished(timeoutMs)) {
        p.kill();
        p.waitForFinished();
    }
    Run r;
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

std::string slurp(const QString& path) {
    std::ifstream in(path.toStdString(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Width and height from a PNG's IHDR chunk (big-endian, at bytes 16..23).
QSize pngSize(const QString& path) {
    const std::string s = slurp(path);
    if (s.size() < 24 || s.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || s.compare(12, 4, "IHDR"))
        return {};
    auto be32 = [&](std::size_t at) {
        return int((unsigned char)s[at] << 24 | (unsigned char)s[at + 1] << 16 |
                   (unsigned char)s[at + 2] << 8 | (unsigned char)s[at + 3]);
    };
    return {be32(16), be32(20)};
}

/// "a (>= 1), b | c" -> {{"a"}, {"b", "c"}} (names only).
std::vector<std::vector<QString>> parseDepends(const QString& field) {
    std::vector<std::vector<QString>> out;
    for (const QString& group : field.split(',', Qt::SkipEmptyParts)) {
        std::vector<QString> alts;
        for (QString alt : group.split('|')) {
            alt = alt.trimmed();
            alts.push_back(alt.left(alt.indexOf(' ') < 0 ? alt.size() : alt.indexOf(' ')));
        }
        out.push_back(alts);
    }
    return out;
}

} // namespace

class TestDeb : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;
    QString deb_;  ///< the package built by cpack
    QString root_; ///< the package unpacked (dpkg-deb -x)
    std::map<QString, QString> control_;

    QString installed(const QString& path) const { return root_ + path; }

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        // cpack on this build tree (it installs what is built; nothing is rebuilt), output
        // outside the build tree.
        const QString out = tmp_.filePath("cpack");
        const Run r = run("cpack", {"--config", GF_BUILD_DIR "/CPackConfig.cmake", "-B", out},
                          QProcessEnvironment::systemEnvironment(), GF_BUILD_DIR);
        QVERIFY2(r.code == 0, qPrintable(r.out + r.err));
        const QStringList debs = QDir(out).entryList({"*.deb"}, QDir::Files);
        QCOMPARE(debs.size(), 1);
        deb_ = out + "/" + debs.front();
        root_ = tmp_.filePath("root");
        const Run x = run("dpkg-deb", {"-x", deb_, root_});
        QVERIFY2(x.code == 0, qPrintable(x.err));
        const Run f = run("dpkg-deb", {"-f", deb_});
        QCOMPARE(f.code, 0);
        QString key;
        for (const QString& line : f.out.split('\n', Qt::SkipEmptyParts)) {
            if (line.startsWith(' ')) {
                control_[key] += "\n" + line;
                continue;
            }
            const int colon = int(line.indexOf(':'));
            key = line.left(colon);
            control_[key] = line.mid(colon + 1).trimmed();
        }
    }

    void fileNameAndControlFields() {
        const Run arch = run("dpkg", {"--print-architecture"});
        const QString expected =
            QString("graspforge_%1_%2.deb").arg(GRASPFORGE_VERSION, arch.out.trimmed());
        QCOMPARE(QFileInfo(deb_).fileName(), expected);
        QCOMPARE(control_["Package"], QString("graspforge"));
        QCOMPARE(control_["Version"], QString(GRASPFORGE_VERSION));
        QCOMPARE(control_["Architecture"], arch.out.trimmed());
        QCOMPARE(control_["Section"], QString("science"));
        QVERIFY(control_["Maintainer"].contains(QRegularExpression("^[^<]+ <[^@>]+@[^>]+>$")));
        QVERIFY(control_["Description"].contains("grasp candidates"));
        QVERIFY(control_["Description"].contains("\n ."));
        // The changelog's latest entry is this version.
        const Run log =
            run("sh", {"-c", "gzip -dc " + installed("/usr/share/doc/graspforge/changelog.gz")});
        QVERIFY2(log.out.startsWith(QString("graspforge (%1) ").arg(GRASPFORGE_VERSION)),
                 qPrintable(log.out.left(80)));
    }

    // Every library the binary needs comes from a package in Depends, and each dependency is
    // a package that is installed here in a version that satisfies it.
    void dependsCoverWhatTheBinaryLinks() {
        const auto depends = parseDepends(control_["Depends"]);
        QVERIFY2(depends.size() >= 10, qPrintable(control_["Depends"]));
        std::set<QString> names;
        for (const auto& alts : depends)
            for (const auto& a : alts)
                names.insert(a);

        const QString bin = installed("/usr/bin/graspforge");
        const Run ldd = run("ldd", {bin});
        QCOMPARE(ldd.code, 0);
        QVERIFY2(!ldd.out.contains("not found"), qPrintable(ldd.out));
        // The direct dependencies (NEEDED), resolved the way ldd resolves them.
        const Run dyn = run("objdump", {"-p", bin});
        QCOMPARE(dyn.code, 0);
        static const QRegularExpression neededRe("NEEDED\\s+(\\S+)");
        std::map<QString, QString> resolved; // soname -> path
        static const QRegularExpression lddRe("^\\s*(\\S+) => (\\S+)");
        for (const QString& line : ldd.out.split('\n')) {
            const auto m = lddRe.match(line);
            if (m.hasMatch())
                resolved[m.captured(1)] = m.captured(2);
        }
        // dpkg knows a file by the path its package ships: the one ldd printed, its link
        // target, or either with or without /usr (merged /usr). One dpkg -S for all of them.
        std::map<QString, QStringList> candidates; // soname -> paths to look up
        QStringList all;
        for (auto it = neededRe.globalMatch(dyn.out); it.hasNext();) {
            const QString soname = it.next().captured(1);
            if (soname.startsWith("ld-linux"))
                continue; // the dynamic loader, from libc6 like libc.so.6
            QVERIFY2(resolved.count(soname), qPrintable(soname));
            QStringList paths{resolved[soname], QFileInfo(resolved[soname]).canonicalFilePath()};
            for (const QString& p : QStringList(paths))
                paths << (p.startsWith("/usr/") ? p.mid(4) : "/usr" + p);
            candidates[soname] = paths;
            all << paths;
        }
        QVERIFY(candidates.size() >= 20);
        std::map<QString, QString> owner; // path -> package
        const Run search = run("dpkg", QStringList{"-S"} + all);
        for (const QString& line : search.out.split('\n', Qt::SkipEmptyParts)) {
            const int sep = int(line.indexOf(": "));
            owner[line.mid(sep + 2)] = line.left(sep).section(':', 0, 0);
        }
        for (const auto& [soname, paths] : candidates) {
            QString pkg;
            for (const QString& p : paths)
                if (pkg.isEmpty() && owner.count(p))
                    pkg = owner[p];
            QVERIFY2(!pkg.isEmpty(), qPrintable(soname + ": no package ships " + paths.join(" ")));
            QVERIFY2(names.count(pkg),
                     qPrintable(soname + " is in " + pkg +
                                ", which Depends does not name: " + control_["Depends"]));
        }

        // Every dependency is installed here, in a version that satisfies it.
        const Run sat = run("dpkg-checkbuilddeps", {"-d", control_["Depends"], "/dev/null"});
        QVERIFY2(sat.code == 0, qPrintable(sat.out + sat.err));
    }

    void contentsAndPermissions() {
        const Run c = run("dpkg-deb", {"-c", deb_});
        QCOMPARE(c.code, 0);
        std::map<QString, QString> entries; // path -> "perms owner"
        for (const QString& line : c.out.split('\n', Qt::SkipEmptyParts)) {
            const QStringList f = line.split(' ', Qt::SkipEmptyParts);
            QVERIFY(f.size() >= 6);
            QVERIFY2(f[1] == "root/root", qPrintable(line));
            entries[f.last()] = f[0];
        }
        QStringList expected = {"./usr/bin/graspforge",
                                "./usr/libexec/graspforge/graspforge-mesh-loader",
                                "./usr/share/man/man1/graspforge.1.gz",
                                "./usr/share/bash-completion/completions/graspforge",
                                "./usr/share/doc/graspforge/copyright",
                                "./usr/share/doc/graspforge/changelog.gz"};
        if (GF_PACKAGE_HAS_GUI) {
            expected << "./usr/share/applications/graspforge.desktop"
                     << "./usr/share/icons/hicolor/scalable/apps/graspforge.svg";
            for (const char* s : {"16", "22", "24", "32", "48", "64", "128", "256", "512"})
                expected << QString("./usr/share/icons/hicolor/%1x%1/apps/graspforge.png").arg(s);
        }
        const QStringList presets =
            QDir(GF_SOURCE_DIR "/resources/presets").entryList({"*.json"}, QDir::Files);
        QVERIFY(presets.size() >= 6);
        for (const QString& p : presets)
            expected << "./usr/share/graspforge/presets/" + p;
        for (const QString& e : expected) {
            QVERIFY2(entries.count(e), qPrintable(e + " is not in the package"));
            QCOMPARE(entries[e],
                     QString(e.contains("/bin/") || e.contains("/libexec/") ? "-rwxr-xr-x"
                                                                            : "-rw-r--r--"));
        }
        // Nothing but files under /usr (and the folders leading to them).
        for (const auto& [path, perms] : entries) {
            QVERIFY2(path == "./" || path.startsWith("./usr/"), qPrintable(path));
            if (perms.startsWith('-'))
                QVERIFY2(expected.contains(path), qPrintable(path + " is not expected"));
        }
        // The binary is stripped and has no RPATH/RUNPATH pointing into the build machine.
        const QString bin = installed("/usr/bin/graspforge");
        const Run dyn = run("objdump", {"-p", bin});
        QVERIFY(!dyn.out.contains("RPATH") && !dyn.out.contains("RUNPATH"));
        const Run file = run("file", {"-L", bin});
        QVERIFY2(file.out.contains("stripped") && !file.out.contains("not stripped"),
                 qPrintable(file.out));
    }

    void lintianReportsNoError() {
        const Run l = run("lintian", {"--fail-on", "error", "--tag-display-limit", "0", deb_});
        qInfo().noquote() << "lintian:" << (l.out + l.err).trimmed();
        QVERIFY2(l.code == 0, qPrintable(l.out + l.err));
        QVERIFY2(!l.out.contains(QRegularExpression("^E: ", QRegularExpression::MultilineOption)),
                 qPrintable(l.out));
    }

    void desktopEntryAndIcons() {
        if (!GF_PACKAGE_HAS_GUI) {
            // A build without the inspector ships no desktop entry (checked in the contents).
            QVERIFY(!QFile::exists(installed("/usr/share/applications/graspforge.desktop")));
            return;
        }
        const QString desktop = installed("/usr/share/applications/graspforge.desktop");
        const Run v = run("desktop-file-validate", {desktop});
        QVERIFY2(v.code == 0 && v.out.isEmpty() && v.err.isEmpty(), qPrintable(v.out + v.err));
        const std::string text = slurp(desktop);
        QVERIFY(text.find("\nExec=graspforge %F\n") != std::string::npos);
        QVERIFY(text.find("\nIcon=graspforge\n") != std::string::npos);
        // Each PNG has the size its folder names; the SVG is an SVG.
        for (int s : {16, 22, 24, 32, 48, 64, 128, 256, 512})
            QCOMPARE(pngSize(installed(
                         QString("/usr/share/icons/hicolor/%1x%1/apps/graspforge.png").arg(s))),
                     QSize(s, s));
        const std::string svg =
            slurp(installed("/usr/share/icons/hicolor/scalable/apps/graspforge.svg"));
        QVERIFY(svg.find("<svg") != std::string::npos &&
                svg.find("viewBox=\"0 0 256 256\"") != std::string::npos);
    }

    // The installed man page and completion are what the installed binary prints.
    void manPageAndCompletionInstalled() {
        const QString bin = installed("/usr/bin/graspforge");
        const Run man = run(bin, {"--print-man"});
        QCOMPARE(man.code, 0);
        const Run gz = run("gzip", {"-dc", installed("/usr/share/man/man1/graspforge.1.gz")});
        QCOMPARE(gz.code, 0);
        QCOMPARE(gz.out, man.out);
        QVERIFY(man.out.contains(".SH OPTIONS"));
        const Run comp = run(bin, {"--print-completion", "bash"});
        QCOMPARE(comp.code, 0);
        QCOMPARE(QString::fromStdString(
                     slurp(installed("/usr/share/bash-completion/completions/graspforge"))),
                 comp.out);
        // man finds the page through the scratch root's manpath.
        const Run page = run("man", {"-M", installed("/usr/share/man"), "-Tutf8", "graspforge"});
        QCOMPARE(page.code, 0);
        QVERIFY(page.out.contains("GRASPFORGE(1)"));
    }

    void presetsInstalled() {
        for (const QString& p :
             QDir(GF_SOURCE_DIR "/resources/presets").entryList({"*.json"}, QDir::Files)) {
            const QString dest = installed("/usr/share/graspforge/presets/" + p);
            QCOMPARE(slurp(dest), slurp(GF_SOURCE_DIR "/resources/presets/" + p));
            QVERIFY(json::parse(slurp(dest)).contains("$name")); // a config file with a title
        }
    }

    // The unpacked binary runs headless on the demo shapes with no LD_LIBRARY_PATH, no display
    // and from an unrelated working directory.
    void installedBinaryExportsTheDemoShapes() {
        const QString bin = installed("/usr/bin/graspforge");
        const Run version = run(bin, {"--version"});
        QCOMPARE(version.code, 0);
        QCOMPARE(version.out.trimmed(), QString("graspforge " GRASPFORGE_VERSION));

        const QString work = tmp_.filePath("work");
        QVERIFY(QDir().mkpath(work));
        const Run r = run(bin, {"--headless", "--output", work + "/out", "--quiet"},
                          cleanEnvironment(), work);
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json ds = json::parse(slurp(work + "/out/dataset.json"));
        QCOMPARE(ds.at("complete").get<bool>(), true);
        QCOMPARE(int(ds.at("objects").size()), 3);
        QCOMPARE(int(ds.at("failures").size()), 0);
        // The manifest of layout 2.0 (docs/DATASET.md): per object its counts, label file and
        // images.
        std::set<std::string> names;
        long long candidates = 0;
        std::size_t images = 0;
        for (const auto& o : ds.at("objects")) {
            names.insert(o.at("name").get<std::string>());
            candidates += o.at("candidates").get<long long>();
            const std::string label = o.at("labels").at("path");
            QVERIFY2(QFile::exists(work + "/out/" + QString::fromStdString(label)), label.c_str());
            for (const auto& img : o.at("images")) {
                QVERIFY2(QFile::exists(work + "/out/" + QString::fromStdString(img)),
                         img.get<std::string>().c_str());
                ++images;
            }
        }
        QCOMPARE(int(names.size()), 3);
        QVERIFY(candidates > 0);
        QVERIFY(images > 0);
    }
};

QTEST_GUILESS_MAIN(TestDeb)
#include "test_deb.moc"
