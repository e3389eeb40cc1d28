// The review saved to disk (docs/DATASET.md, "Review"), on real exports in both label formats:
// a label file read and written back keeps its bytes; `graspforge prune` changes exactly the
// statuses its rule selects (checked against values read by the test's own reader) and nothing
// else, leaves untouched files byte-identical and the dataset valid; the model's undo and redo
// are exact and its rule gives the CLI's statuses; a re-export refuses to replace reviewed
// labels unless told to.
#include "core/common/Sha256.h"
#include "core/dataset/LabelFile.h"
#include "core/dataset/Review.h"
#include "support/CliRun.h"
#include "support/DatasetReader.h"
#include "support/JsonSchema.h"

#include <QtTest>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

using nlohmann::json;
using namespace gftest;
namespace fs = std::filesystem;

namespace {

std::map<std::string, std::string> snapshot(const fs::path& root) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        const std::string rel = fs::relative(e.path(), root).generic_string();
        if (e.is_regular_file() && rel.rfind(".graspforge/", 0) != 0 && rel != "report.json")
            files[rel] = slurpFile(e.path());
    }
    return files;
}

std::vector<std::string> schemaProblems(const json& doc, const char* schema) {
    SchemaChecker c(json::parse(slurpFile(std::string(GF_SOURCE_DIR "/docs/") + schema)));
    return c.check(doc);
}

/// Everything of two label files except the statuses, the reviewed flags, the kept/pruned/
/// reviewed counts (read by the test's own reader).
QString differenceBesidesReview(const Labels& a, const Labels& b) {
    if (a.id != b.id || a.name != b.name || a.source != b.source || a.sha256 != b.sha256 ||
        a.resumeKey != b.resumeKey || a.gripper != b.gripper || a.object != b.object)
        return "identity or object record";
    if (a.candidates.size() != b.candidates.size())
        return "candidate count";
    for (std::size_t i = 0; i < a.candidates.size(); ++i) {
        const Candidate &x = a.candidates[i], &y = b.candidates[i];
        if (x.id != y.id || x.contacts != y.contacts || x.normals != y.normals ||
            x.center != y.center || x.axis != y.axis || x.approach != y.approach ||
            x.T_object_gripper != y.T_object_gripper || x.width != y.width || x.mode != y.mode ||
            x.freeApproaches != y.freeApproaches || x.trials != y.trials ||
            x.metrics.size() != y.metrics.size())
            return QString("candidate %1").arg(i);
        for (const auto& [k, v] : x.metrics)
            if (!y.metrics.count(k) ||
                !((std::isnan(v) && std::isnan(y.metrics.at(k))) || v == y.metrics.at(k)))
                return QString("candidate %1 metric %2").arg(i).arg(k.c_str());
    }
    if (a.views.size() != b.views.size())
        return "view count";
    for (std::size_t v = 0; v < a.views.size(); ++v) {
        const View &x = a.views[v], &y = b.views[v];
        if (x.index != y.index || x.png != y.png || x.T_world_camera != y.T_world_camera ||
            x.grasps.size() != y.grasps.size())
            return QString("view %1").arg(v);
        for (std::size_t g = 0; g < x.grasps.size(); ++g)
            if (x.grasps[g].candidate != y.grasps[g].candidate ||
                x.grasps[g].pixels != y.grasps[g].pixels ||
                x.grasps[g].visible != y.grasps[g].visible)
                return QString("view %1 grasp %2").arg(v).arg(g);
    }
    if (a.files.size() != b.files.size())
        return "files";
    for (std::size_t i = 0; i < a.files.size(); ++i)
        if (a.files[i].path != b.files[i].path || a.files[i].sha256 != b.files[i].sha256)
            return "files";
    for (const char* k : {"candidates", "views", "view_grasps"})
        if (a.counts.at(k) != b.counts.at(k))
            return QString("counts.") + k;
    return {};
}

/// Shortest round-trip form: the rule compares with exactly the value in the file.
std::string fmt(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

} // namespace

class TestPrune : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;
    QString dir(const QString& name) { return tmp_.path() + "/" + name; }

    /// A small export (three demo shapes, 100 candidates, 2 views) into `out`.
    void exportTo(const QString& out, const char* labels, const json& more = json::object()) {
        json extra = {{"export", {{"labels", labels}}}};
        extra.merge_patch(more);
        const QString cfg = writeConfig(tmp_.path(), extra, QString("cfg-%1.json").arg(labels));
        const Run r = runApp({"--headless", "--config", cfg, "--output", out, "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
    }

    /// The label file of `id` in `out`, by the manifest.
    static std::string labelRel(const QString& out, const std::string& id) {
        const json m = json::parse(slurpFile(out.toStdString() + "/dataset.json"));
        for (const auto& o : m["objects"])
            if (o["id"] == id)
                return o["labels"]["path"];
        return {};
    }

    /// A rule over epsilon that splits the object's candidates (at the median of its distinct
    /// values), and the indices it selects.
    static std::pair<std::string, std::set<int>> medianRule(const Labels& L) {
        std::vector<double> eps;
        for (const auto& c : L.candidates)
            if (c.metrics.count("epsilon") && !std::isnan(c.metrics.at("epsilon")))
                eps.push_back(c.metrics.at("epsilon"));
        std::sort(eps.begin(), eps.end());
        eps.erase(std::unique(eps.begin(), eps.end()), eps.end());
        const double t = eps.empty() ? 0 : eps[eps.size() / 2];
        std::set<int> expect;
        for (std::size_t i = 0; i < L.candidates.size(); ++i) {
            const auto& m = L.candidates[i].metrics;
            if (m.count("epsilon") && !std::isnan(m.at("epsilon")) && m.at("epsilon") < t)
                expect.insert(int(i));
        }
        return {"epsilon < " + fmt(t), expect};
    }

private slots:
    void initTestCase() { QVERIFY(tmp_.isValid()); }

    // The review saves through writeLabelFile: an unchanged file must come back byte for byte.
    void labelFilesReadAndWrittenBackKeepTheirBytes() {
        for (const char* labels : {"json", "hdf5"}) {
            const QString out = dir(QString("same-%1").arg(labels));
            exportTo(out, labels, {{"export", {{"json_indent", 1}}}});
            const json m = json::parse(slurpFile(out.toStdString() + "/dataset.json"));
            QCOMPARE(m["objects"].size(), std::size_t(3));
            for (const auto& o : m["objects"]) {
                const fs::path file =
                    out.toStdString() + "/" + o["labels"]["path"].get<std::string>();
                const gf::LabelData d = gf::readLabels(file);
                QVERIFY(!d.candidates.empty() && !d.views.empty());
                const fs::path again = file.string() + ".again";
                gf::writeLabelFile(d,
                                   std::string(labels) == "json" ? gf::LabelFormat::Json
                                                                 : gf::LabelFormat::Hdf5,
                                   again, 1);
                QVERIFY2(slurpFile(file) == slurpFile(again), qPrintable(file.string().c_str()));
                fs::remove(again);
            }
        }
    }

    void pruneChangesExactlyTheStatusesItsRuleSelects() {
        for (const char* labels : {"json", "hdf5"}) {
            const QString out = dir(QString("prune-%1").arg(labels));
            exportTo(out, labels);
            const std::string root = out.toStdString() + "/";
            const std::string id = "cube";
            const std::string rel = labelRel(out, id);
            QVERIFY(!rel.empty());
            const auto before = snapshot(root);
            const Labels L0 = readLabelFile(root + rel);
            const auto [rule, expect] = medianRule(L0);
            QVERIFY2(!expect.empty() && expect.size() < L0.candidates.size(), rule.c_str());

            // A dry run reports and changes nothing.
            Run r = runApp({"prune", out, "--where", QString::fromStdString(rule), "--object",
                            QString::fromStdString(id), "--dry-run"});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QVERIFY2(r.out.contains(QRegularExpression(
                         QString("(^|\\n)cube +would prune %1; ").arg(expect.size()))),
                     qPrintable(r.out));
            QVERIFY(snapshot(root) == before);

            r = runApp({"prune", out, "--where", QString::fromStdString(rule), "--object",
                        QString::fromStdString(id)});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QVERIFY2(r.out.contains(
                         QRegularExpression(QString("(^|\\n)cube +pruned %1; %2 of %3 kept\\n")
                                                .arg(expect.size())
                                                .arg(L0.candidates.size() - expect.size())
                                                .arg(L0.candidates.size()))),
                     qPrintable(r.out));
            QVERIFY2(r.out.contains(QRegularExpression(
                         QString("\\ntotal +pruned %1 in 1 of 1 objects \\(%2\\)\\n$")
                             .arg(expect.size())
                             .arg(QRegularExpression::escape(QString::fromStdString(rule))))),
                     qPrintable(r.out));

            // Exactly the selected statuses changed; every record is still there.
            const Labels L1 = readLabelFile(root + rel);
            const QString diff = differenceBesidesReview(L0, L1);
            QVERIFY2(diff.isEmpty(), qPrintable(diff));
            for (std::size_t i = 0; i < L1.candidates.size(); ++i) {
                QCOMPARE(L0.candidates[i].status, std::string("kept"));
                QCOMPARE(L1.candidates[i].status,
                         std::string(expect.count(int(i)) ? "pruned" : "kept"));
                QVERIFY(!L1.candidates[i].reviewed);
            }
            QCOMPARE(L1.counts.at("pruned"), (long long)expect.size());
            QCOMPARE(L1.counts.at("kept"), (long long)(L0.candidates.size() - expect.size()));

            // Each view's grasps carry their candidate's status; the review entry says what
            // was done.
            const gf::LabelData d = gf::readLabels(root + rel);
            QCOMPARE(d.summary.version, std::string("2.1"));
            long long viewPruned = 0;
            for (const auto& v : d.views) {
                QCOMPARE(v.status.size(), v.candidates.size());
                for (std::size_t g = 0; g < v.candidates.size(); ++g) {
                    const bool p = expect.count(v.candidates[g]) > 0; // views name rows
                    QCOMPARE(v.status[g], std::string(p ? "pruned" : "kept"));
                    viewPruned += p;
                }
            }
            QVERIFY(viewPruned > 0);
            QCOMPARE(d.review.size(), std::size_t(1));
            QCOMPARE(d.review[0]["rules"], json::array({rule}));
            QCOMPARE(d.review[0]["tool"], json("graspforge prune"));
            QCOMPARE(d.review[0]["changed"]["pruned"].get<long long>(), (long long)expect.size());
            QCOMPARE(d.review[0]["counts"]["pruned"].get<long long>(), (long long)expect.size());
            QVERIFY(!d.review[0]["by"].get<std::string>().empty());
            QVERIFY(d.review[0]["at"].get<std::string>().size() == 20);

            // Every other file is byte-identical; the manifest differs only where it must.
            const auto after = snapshot(root);
            QCOMPARE(after.size(), before.size());
            for (const auto& [path, bytes] : before)
                if (path != rel && path != "dataset.json")
                    QVERIFY2(after.at(path) == bytes, path.c_str());
            QVERIFY(after.at(rel) != before.at(rel));
            json m0 = json::parse(before.at("dataset.json"));
            const json m1 = json::parse(after.at("dataset.json"));
            for (auto& o : m0["objects"])
                if (o["id"] == id) {
                    o["pruned"] = expect.size();
                    o["kept"] = L0.candidates.size() - expect.size();
                    o["labels"]["size"] = after.at(rel).size();
                    o["labels"]["sha256"] = gf::sha256Hex(after.at(rel));
                }
            m0["version"] = "2.1";
            m0["review"] = m1["review"];
            QCOMPARE(m1, m0);
            QCOMPARE(m1["review"].size(), std::size_t(1));
            QCOMPARE(m1["review"][0]["objects"], json::array({id}));
            QVERIFY(schemaProblems(m1, "dataset.schema.json").empty());
            if (std::string(labels) == "json") {
                const auto problems =
                    schemaProblems(json::parse(after.at(rel)), "labels.schema.json");
                QVERIFY2(problems.empty(), problems.empty() ? "" : problems[0].c_str());
            }
            const auto bad = verifyDataset(root);
            QVERIFY2(bad.empty(), bad.empty() ? "" : bad[0].c_str());

            // The same rule again prunes nothing new and writes nothing.
            r = runApp({"prune", out, "--where", QString::fromStdString(rule), "--object",
                        QString::fromStdString(id)});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QVERIFY2(r.out.contains(QRegularExpression("(^|\\n)cube +pruned 0; ")),
                     qPrintable(r.out));
            QVERIFY(snapshot(root) == after);
        }
    }

    void badRulesAndDatasetsAreRefusedClearly() {
        const QString out = dir("bad");
        exportTo(out, "json");
        const auto before = snapshot(out.toStdString());
        Run r = runApp({"prune", out, "--where", "epsilom < 0.002"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("column 1: unknown field \"epsilom\" (did you mean epsilon?)") &&
                     r.err.contains("force_closure") && r.err.contains("width"),
                 qPrintable(r.err));
        r = runApp({"prune", out, "--where", "width >"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("column 8: expected a number after \">\""), qPrintable(r.err));
        r = runApp({"prune", out, "--where", "width > 0", "--object", "pyramid"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("--object pyramid: no such object"), qPrintable(r.err));
        r = runApp({"prune", out});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("--where RULE is required"), qPrintable(r.err));
        r = runApp({"prune", out, "--where", "width > 0", "--force"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("unknown option --force"), qPrintable(r.err));
        QVERIFY(snapshot(out.toStdString()) == before);

        r = runApp({"prune", dir("nowhere"), "--where", "width > 0"});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("no dataset manifest"), qPrintable(r.err));
        // The single-file JSON is not reviewable: it says where to go instead.
        r = runApp({"export-json", out, dir("single")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        r = runApp({"prune", dir("single"), "--where", "width > 0"});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("single-file JSON"), qPrintable(r.err));
        // A label file that changed size since the export is named.
        const std::string rel = labelRel(out, "sphere");
        {
            std::ofstream f(out.toStdString() + "/" + rel, std::ios::app);
            f << " ";
        }
        r = runApp({"prune", out, "--where", "width > 0"});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains(QString::fromStdString(rel)) && r.err.contains("manifest records"),
                 qPrintable(r.err));
    }

    // The model the inspector drives: undo and redo restore exact states, a save writes what
    // the CLI writes for the same rule, and a dataset changed on disk is not overwritten.
    void modelUndoRedoAndSaveMatchTheCli() {
        const QString a = dir("model-a"), b = dir("model-b");
        exportTo(a, "json");
        fs::copy(a.toStdString(), b.toStdString(), fs::copy_options::recursive);
        gf::ReviewDataset ds = gf::ReviewDataset::open(a.toStdString() + "/dataset.json");
        QCOMPARE(ds.objects().size(), std::size_t(3));
        const gf::ReviewCounts c0 = ds.counts();
        QCOMPARE(c0.pruned, 0LL);
        std::vector<gf::ReviewState> s0;
        for (const auto& o : ds.objects())
            s0.insert(s0.end(), o.state.begin(), o.state.end());
        auto states = [&] {
            std::vector<gf::ReviewState> s;
            for (const auto& o : ds.objects())
                s.insert(s.end(), o.state.begin(), o.state.end());
            return s;
        };
        // A threshold inside the data: the median of the distinct epsilons.
        std::vector<double> eps;
        for (const auto& o : ds.objects())
            for (const auto& c : o.labels.candidates)
                if (c.metrics.count("epsilon") && !std::isnan(c.metrics.at("epsilon")))
                    eps.push_back(c.metrics.at("epsilon"));
        std::sort(eps.begin(), eps.end());
        eps.erase(std::unique(eps.begin(), eps.end()), eps.end());
        QVERIFY(eps.size() > 2);
        const gf::ReviewRule rule =
            ds.parseRule("epsilon < " + fmt(eps[eps.size() / 2]) + " or width > 0.07");
        const gf::ReviewAction click = ds.setPruned({{0, 0}, {1, 2}, {2, 1}, {1, 2}}, true);
        QCOMPARE(click.changes.size(), std::size_t(3));
        QCOMPARE(click.text, std::string("Prune 3 candidates"));
        ds.apply(click);
        const auto afterClick = states();
        const gf::ReviewAction bulk = ds.pruneWhere(rule);
        QVERIFY(!bulk.empty());
        ds.apply(bulk);
        const auto afterBulk = states();
        const gf::ReviewAction mark = ds.setReviewed({{0, 0}, {0, 1}}, true);
        ds.apply(mark);
        QCOMPARE(ds.counts().reviewed, 2LL);
        ds.revert(mark);
        QVERIFY(states() == afterBulk);
        ds.revert(bulk);
        QVERIFY(states() == afterClick);
        ds.apply(bulk);
        QVERIFY(states() == afterBulk);
        ds.revert(bulk);
        ds.revert(click);
        QVERIFY(states() == s0);
        QVERIFY(!ds.modified());
        QCOMPARE(ds.save().objects.size(), std::size_t(0)); // nothing to write
        ds.apply(click);
        ds.apply(bulk);
        QVERIFY(ds.modified());
        gf::ReviewSaveOptions so;
        so.by = "tester";
        so.tool = "graspforge inspector";
        so.at = "2026-12-15T08:00:00Z";
        const gf::ReviewSaveResult res = ds.save(so);
        QVERIFY(!res.objects.empty());
        QVERIFY(!ds.modified());
        QCOMPARE(res.entry["rules"], json::array({rule.text()}));
        QCOMPARE(res.entry["by"], json("tester"));
        const auto bad = verifyDataset(a.toStdString());
        QVERIFY2(bad.empty(), bad.empty() ? "" : bad[0].c_str());

        // The CLI with the same rule on the copy, plus the three clicks, gives the same
        // statuses as the model saved.
        const Run r = runApp({"prune", b, "--where", QString::fromStdString(rule.text())});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        gf::ReviewDataset cli = gf::ReviewDataset::open(b.toStdString());
        cli.apply(cli.setPruned({{0, 0}, {1, 2}, {2, 1}}, true));
        const gf::ReviewDataset back = gf::ReviewDataset::open(a.toStdString());
        for (std::size_t o = 0; o < back.objects().size(); ++o)
            QVERIFY(back.objects()[o].state == cli.objects()[o].state);

        // Changed on disk since it was opened: refused, nothing written.
        gf::ReviewDataset stale = gf::ReviewDataset::open(a.toStdString());
        stale.apply(stale.setPruned({{0, 5}}, !stale.pruned({0, 5})));
        {
            std::ofstream f(a.toStdString() + "/dataset.json", std::ios::app);
            f << "\n";
        }
        const auto onDisk = snapshot(a.toStdString());
        bool refused = false;
        try {
            stale.save();
        } catch (const gf::IoError& e) {
            refused = QString(e.what()).contains("changed on disk since the dataset was opened");
        }
        QVERIFY(refused);
        QVERIFY(snapshot(a.toStdString()) == onDisk);
    }

    void reexportRefusesToReplaceReviewedLabels() {
        const QString out = dir("reexport");
        exportTo(out, "json");
        Run r = runApp({"prune", out, "--where", "width > 0.03", "--object", "cube"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const std::string rel = labelRel(out, "cube");
        const auto reviewed = snapshot(out.toStdString());
        QVERIFY(Labels(readLabelFile(out.toStdString() + "/" + rel)).counts.at("pruned") > 0);

        const QString cfg = tmp_.path() + "/cfg-json.json";
        r = runApp({"--headless", "--config", cfg, "--output", out, "--quiet"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("holds reviewed labels") &&
                     r.err.contains(QString::fromStdString(rel)) &&
                     r.err.contains("--overwrite-review"),
                 qPrintable(r.err));
        QVERIFY(snapshot(out.toStdString()) == reviewed);

        // --resume with the same config and meshes reuses the reviewed file as it is.
        r = runApp({"--headless", "--config", cfg, "--output", out, "--quiet", "--resume"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(slurpFile(out.toStdString() + "/" + rel) == reviewed.at(rel));
        const json m = json::parse(slurpFile(out.toStdString() + "/dataset.json"));
        for (const auto& o : m["objects"])
            if (o["id"] == "cube")
                QVERIFY(o["pruned"].get<long long>() > 0);

        // A changed config would redo the object: refused even with --resume.
        const QString cfg2 =
            writeConfig(tmp_.path(), {{"sampling", {{"count", 210}}}}, "cfg2.json");
        r = runApp({"--headless", "--config", cfg2, "--output", out, "--quiet", "--resume"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("holds reviewed labels"), qPrintable(r.err));

        r = runApp(
            {"--headless", "--config", cfg2, "--output", out, "--quiet", "--overwrite-review"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const Labels L = readLabelFile(out.toStdString() + "/" + rel);
        QCOMPARE(L.counts.at("pruned"), 0LL);
        for (const auto& c : L.candidates)
            QCOMPARE(c.status, std::string("kept"));
    }
};

QTEST_GUILESS_MAIN(TestPrune)
#include "test_prune.moc"
