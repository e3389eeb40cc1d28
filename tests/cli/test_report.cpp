// `graspforge report OUT` and `--report`, through the real binary with no display: the files it
// writes, pictures that are not blank (pixel statistics), an HTML page whose every reference
// exists, zero-candidate objects with the filter and the size that explain them (in the report
// and in the export's summary), failures, bad usage, and a dataset left untouched.
#include "core/mesh/Primitives.h"
#include "support/CliRun.h"

#include <nlohmann/json.hpp>

#include <QCryptographicHash>
#include <QFile>
#include <QImage>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <set>

using gftest::Run;
using gftest::runApp;
using nlohmann::json;

namespace {

json loadJson(const QString& path) {
    QFile f(path);
    f.open(QIODevice::ReadOnly);
    return json::parse(f.readAll().toStdString());
}

QString slurp(const QString& path) {
    QFile f(path);
    f.open(QIODevice::ReadOnly);
    return QString::fromUtf8(f.readAll());
}

struct PixelStats {
    double meanLuma = 0, stdLuma = 0;
    int colours = 0;    ///< distinct RGB values (capped by the sampling)
    long saturated = 0; ///< strongly coloured pixels (the grasps, the bars)
};

PixelStats stats(const QImage& img) {
    PixelStats s;
    std::set<QRgb> colours;
    double sum = 0, sum2 = 0;
    long n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const QColor c = img.pixelColor(x, y);
            const double l = 0.299 * c.red() + 0.587 * c.green() + 0.114 * c.blue();
            sum += l;
            sum2 += l * l;
            ++n;
            colours.insert(c.rgb());
            if (c.hsvSaturation() > 150 && c.value() > 150)
                ++s.saturated;
        }
    s.meanLuma = sum / double(n);
    s.stdLuma = std::sqrt(std::max(0.0, sum2 / double(n) - s.meanLuma * s.meanLuma));
    s.colours = int(colours.size());
    return s;
}

/// Every src="..." / href="..." of the page, as a path relative to its folder.
QStringList references(const QString& html) {
    QStringList out;
    static const QRegularExpression re("(?:src|href)=\"([^\"#]+)\"");
    for (auto it = re.globalMatch(html); it.hasNext();)
        out << it.next().captured(1).replace("%25", "%").replace("&amp;", "&");
    return out;
}

QByteArray hashFiles(const QString& dir) {
    QCryptographicHash h(QCryptographicHash::Sha256);
    for (const QString& f : gftest::datasetFiles(dir)) {
        if (f == "report.html" || f.startsWith("report/"))
            continue;
        QFile file(dir + "/" + f);
        file.open(QIODevice::ReadOnly);
        h.addData(f.toUtf8());
        h.addData(file.readAll());
    }
    return h.result();
}

} // namespace

class TestReport : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;

    QString dir(const QString& name) const { return tmp_.path() + "/" + name; }

    void checkReport(const QString& out, const QString& gripper) {
        const json m = loadJson(out + "/dataset.json");
        const QString html = slurp(out + "/report.html");
        QVERIFY(html.startsWith("<!DOCTYPE html>"));
        QVERIFY(html.contains("Selection funnel") && html.contains("Contact sheets"));
        QVERIFY(html.contains("gripper <b>" + gripper + "</b>"));
        QStringList expected = {"report/funnel.png"};
        for (const auto& mc : m["metrics"])
            expected << "report/metric_" + QString::fromStdString(mc["name"]) + ".png";
        for (const auto& o : m["objects"])
            expected << "report/sheets/" + QString::fromStdString(o["id"]) + ".png";
        const QStringList refs = references(html);
        for (const QString& e : expected)
            QVERIFY2(refs.contains(e), qPrintable(e));
        for (const QString& r : refs) {
            QVERIFY2(QFile::exists(out + "/" + r), qPrintable(r));
            const QImage img(out + "/" + r);
            QVERIFY2(!img.isNull() && img.width() >= 300 && img.height() >= 150, qPrintable(r));
            const PixelStats s = stats(img);
            // Not blank: a picture with text, axes and bars or depth has many grey levels.
            QVERIFY2(s.stdLuma > 15 && s.colours > 20,
                     qPrintable(r + ": std " + QString::number(s.stdLuma)));
            if (r.startsWith("report/sheets/")) {
                // The visible grasps are drawn in colour over the grey depth.
                const std::string id = r.mid(14).chopped(4).toStdString();
                long long viewGrasps = 0;
                for (const auto& o : m["objects"])
                    if (o["id"] == id)
                        viewGrasps = o["view_grasps"];
                QVERIFY2(viewGrasps > 0, qPrintable(r));
                QVERIFY2(s.saturated > 30,
                         qPrintable(r + ": " + QString::number(s.saturated) + " coloured pixels"));
            }
            if (r == "report/funnel.png")
                QVERIFY(s.saturated > 1000); // the bars
        }
        // Every PNG under report/ is referenced by the page (no orphan).
        QDirIterator it(out + "/report", QDir::Files, QDirIterator::Subdirectories);
        while (it.hasNext()) {
            const QString f = QDir(out).relativeFilePath(it.next());
            QVERIFY2(refs.contains(f), qPrintable(f));
        }
    }

private slots:
    void initTestCase() { QVERIFY(tmp_.isValid()); }

    void reportOfAnExportForEveryGripper() {
        for (const QString gripper : {"parallel_jaw", "vacuum", "three_finger"}) {
            const QString out = dir("export-" + gripper);
            const QString cfg = gftest::writeConfig(
                tmp_.path(),
                {{"gripper", {{"type", gripper.toStdString()}}},
                 {"render", {{"views", 3}}},
                 {"camera", {{"width", 320}, {"height", 240}, {"fx", 300}, {"fy", 300}}}},
                gripper + ".json");
            Run r = runApp({"--headless", "--config", cfg, "--output", out, "--report"});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QVERIFY2(r.err.contains("graspforge: report of 3 objects (0 with zero candidates, 0 "
                                    "failed)"),
                     qPrintable(r.err));
            QVERIFY2(!r.err.contains("QStandardPaths"), qPrintable(r.err));
            checkReport(out, gripper);
            // `graspforge report` again gives the same page and leaves the dataset as it was.
            const QByteArray before = hashFiles(out);
            const QString html = slurp(out + "/report.html");
            r = runApp({"report", out});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QCOMPARE(hashFiles(out), before);
            QCOMPARE(slurp(out + "/report.html"), html);
        }
    }

    void zeroCandidateObjectsSayWhy() {
        // Demo shapes four times too big for the 0.07 m jaw: the summary and the report name the
        // filter that removed the last candidates and the size that explains it.
        const QString out = dir("too-big");
        const QString cfg =
            gftest::writeConfig(tmp_.path(), {{"mesh", {{"scale", 4.0}}}}, "big.json");
        Run r = runApp({"--headless", "--config", cfg, "--output", out, "--quiet"});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.err.contains("3 object(s) exported with zero grasp candidates"),
                 qPrintable(r.err));
        QVERIFY2(r.err.contains(QRegularExpression(
                     "cube: [a-z_]+ removed the last [0-9]+; smallest bounding-box extent 0.2 m > "
                     "max_width 0.07 m")),
                 qPrintable(r.err));
        QVERIFY2(r.err.contains("sphere: pair_search removed the last 200; smallest bounding-box "
                                "extent 0.24 m > max_width 0.07 m"),
                 qPrintable(r.err));
        r = runApp({"report", out});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(r.err.contains("3 with zero candidates"));
        const QString html = slurp(out + "/report.html");
        const auto z = html.indexOf("<h2>Objects with zero candidates</h2>");
        const auto f = html.indexOf("<h2>Failures</h2>");
        QVERIFY(z > 0 && f > z);
        const QString section = html.mid(z, f - z);
        for (const char* id : {"cube", "cylinder", "sphere"})
            QVERIFY2(section.contains(QString("<b>") + id + "</b>"), id);
        QVERIFY(section.contains("smallest bounding-box extent 0.2 m &gt; max_width 0.07 m"));
        // Their sheets show the depth without grasps (nothing coloured to draw).
        const PixelStats s = stats(QImage(out + "/report/sheets/cube.png"));
        QVERIFY(s.stdLuma > 15 && s.saturated == 0);
    }

    void failuresAreListed() {
        const QString in = dir("mixed");
        QDir().mkpath(in);
        gftest::writeObj((in + "/good.obj").toStdString(), gf::primitives::box(0.04, 0.05, 0.06));
        gftest::writeText((in + "/broken.obj").toStdString(), "v 0 0 0\nf 1 2 3\n");
        const QString out = dir("mixed-out");
        Run r = runApp({"--headless", "--config", gftest::writeConfig(tmp_.path()), "--input", in,
                        "--output", out, "--quiet", "--report"});
        QCOMPARE(r.code, 1); // an object failed; the report is still written
        QVERIFY2(r.err.contains("1 failed)"), qPrintable(r.err));
        const QString html = slurp(out + "/report.html");
        const auto f = html.indexOf("<h2>Failures</h2>");
        QVERIFY(f > 0);
        QVERIFY2(html.indexOf("<td>broken</td>", f) > f, qPrintable(html.mid(f, 400)));
        QVERIFY(!html.mid(f, html.indexOf("<h2>", f + 5) - f).contains("None."));
    }

    void stalePicturesGoAndBadUsageIsRefused() {
        const QString out = dir("export-vacuum");
        QVERIFY(QFile::exists(out + "/dataset.json"));
        gftest::writeText((out + "/report/sheets/gone.png").toStdString(), "x");
        Run r = runApp({"report", out});
        QCOMPARE(r.code, 0);
        QVERIFY(!QFile::exists(out + "/report/sheets/gone.png"));

        r = runApp({"report", dir("nothing-here")});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("nothing-here/dataset.json: cannot read"), qPrintable(r.err));
        QVERIFY(!QFile::exists(dir("nothing-here") + "/report.html"));
        r = runApp({"report"});
        QCOMPARE(r.code, 2);
        QVERIFY(r.err.contains("report expects one dataset folder"));
        r = runApp({"report", out, out});
        QCOMPARE(r.code, 2);
        r = runApp({"report", "--colour", out});
        QCOMPARE(r.code, 2);
        QVERIFY(r.err.contains("report: unknown option --colour"));
        r = runApp({"report", "--help"});
        QCOMPARE(r.code, 0);
        QVERIFY(r.out.contains("Usage: graspforge report DATASET"));
        // A single-file JSON is not an export folder.
        QVERIFY(runApp({"export-json", out, dir("single")}).code == 0);
        r = runApp({"report", dir("single")});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("layout \"single-file\""), qPrintable(r.err));
    }
};

QTEST_GUILESS_MAIN(TestReport)
#include "test_report.moc"
