// The layers of core/ are enforced by the build (core/CMakeLists.txt): each module's include path
// holds the public headers of the modules it links and nothing else. This test asks the compiler
// itself, with each module's real include flags (build/layers.txt, generated from the targets),
// which headers resolve: exactly those of the module and the modules below it that it links, and
// never another module's internal/ headers. It also checks the order of docs/ARCHITECTURE.md:
// no module links one above it.
#include <QProcess>
#include <QTemporaryDir>
#include <QTest>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Module {
    std::string name;
    std::set<std::string> closure; ///< modules it links, transitively
    std::string header, internalHeader;
    std::vector<std::string> includeDirs;
};

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    std::istringstream in(s);
    while (std::getline(in, cur, sep))
        if (!cur.empty())
            out.push_back(cur);
    return out;
}

std::vector<Module> readManifest() {
    std::ifstream in(GF_LAYER_MANIFEST);
    std::vector<Module> mods;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string tag, name, closure, header, internal, dirs;
        ls >> tag >> name >> closure >> header >> internal >> dirs;
        if (tag != "module")
            continue;
        Module m;
        m.name = name;
        if (closure != "-")
            for (const auto& c : split(closure, ','))
                m.closure.insert(c);
        m.header = header;
        m.internalHeader = internal == "-" ? "" : internal;
        m.includeDirs = split(dirs, '|');
        mods.push_back(m);
    }
    return mods;
}

/// Runs the C++ compiler's preprocessor on `source` with `dirs` on the include path; returns its
/// exit code, with its output in `out`.
int preprocess(const std::string& source, const std::vector<std::string>& dirs, QString& out) {
    QTemporaryDir tmp;
    const QString file = tmp.filePath("probe.cpp");
    {
        std::ofstream f(file.toStdString());
        f << source;
    }
    QStringList args = {"-std=c++20", "-E", "-P", file};
    for (const auto& d : dirs)
        args << "-I" + QString::fromStdString(d);
    QProcess p;
    p.setProcessChannelMode(QProcess::MergedChannels);
    p.start(GF_CXX_COMPILER, args);
    if (!p.waitForFinished(120000))
        return -1;
    out = QString::fromLocal8Bit(p.readAll());
    return p.exitCode();
}

// Bottom first, as docs/ARCHITECTURE.md draws them.
const std::vector<std::string> kOrder = {"common",   "options",  "grasp",    "mesh",
                                         "geometry", "sampling", "grippers", "physics",
                                         "metrics",  "render",   "dataset",  "pipeline"};

} // namespace

class TestLayers : public QObject {
    Q_OBJECT
    std::vector<Module> mods_;

private slots:
    void initTestCase() {
        mods_ = readManifest();
        QCOMPARE(int(mods_.size()), int(kOrder.size()));
        for (std::size_t i = 0; i < kOrder.size(); ++i)
            QCOMPARE(QString::fromStdString(mods_[i].name), QString::fromStdString(kOrder[i]));
    }

    void noModuleLinksUpward() {
        for (std::size_t i = 0; i < mods_.size(); ++i)
            for (const auto& d : mods_[i].closure) {
                const auto pos = std::find(kOrder.begin(), kOrder.end(), d);
                QVERIFY2(pos != kOrder.end(), d.c_str());
                QVERIFY2(std::size_t(pos - kOrder.begin()) < i,
                         (mods_[i].name + " links " + d + ", which is not below it").c_str());
            }
    }

    /// For each module, exactly its own and its dependencies' public headers resolve, and no
    /// internal header of any module does.
    void visibleHeadersAreTheDependencies() {
        for (const Module& m : mods_) {
            std::string src;
            for (const Module& n : mods_) {
                src += "#if __has_include(\"core/" + n.name + "/" + n.header + "\")\nPUBLIC " +
                       n.name + "\n#endif\n";
                if (!n.internalHeader.empty())
                    src += "#if __has_include(\"core/" + n.name + "/internal/" + n.internalHeader +
                           "\")\nINTERNAL " + n.name + "\n#endif\n";
            }
            QString out;
            QCOMPARE(preprocess(src, m.includeDirs, out), 0);
            std::set<std::string> seen;
            for (const QString& l : out.split('\n', Qt::SkipEmptyParts)) {
                const QStringList w = l.split(' ', Qt::SkipEmptyParts);
                QVERIFY2(w.size() == 2 && w[0] == "PUBLIC",
                         qPrintable("module " + QString::fromStdString(m.name) + " sees " + l));
                seen.insert(w[1].toStdString());
            }
            std::set<std::string> expected = m.closure;
            expected.insert(m.name);
            QVERIFY2(seen == expected,
                     qPrintable("module " + QString::fromStdString(m.name) + ": visible " +
                                QString::number(seen.size()) + " modules, expected " +
                                QString::number(expected.size())));
        }
    }

    /// A real upward include fails to preprocess: grippers cannot include metrics, and the
    /// error names the header. (The same include compiles for metrics itself.)
    void upwardIncludeFails() {
        const Module* grippers = nullptr;
        const Module* metrics = nullptr;
        for (const Module& m : mods_) {
            if (m.name == "grippers")
                grippers = &m;
            if (m.name == "metrics")
                metrics = &m;
        }
        QVERIFY(grippers && metrics);
        const std::string src = "#include \"core/metrics/" + metrics->header + "\"\nint x;\n";
        QString out;
        QVERIFY(preprocess(src, grippers->includeDirs, out) != 0);
        QVERIFY2(out.contains(QString::fromStdString("core/metrics/" + metrics->header)),
                 qPrintable(out.left(400)));
        QCOMPARE(preprocess(src, metrics->includeDirs, out), 0);
    }
};

QTEST_APPLESS_MAIN(TestLayers)
#include "test_layers.moc"
