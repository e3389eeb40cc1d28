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

    // The review reads label files with a scanner that skips what it does not use and saves by
    // editing the bytes in place: what it reads must equal the full reader's values, and what it
    // writes must equal the writer's bytes for the same labels, compact and indented, on the
    // first review and on one over an existing history.
    void skimAndSpliceEqualTheFullReaderAndWriter() {
        for (int indent : {-1, 2}) {
            const QString out = dir(QString("skim-%1").arg(indent));
            exportTo(out, "json", {{"export", {{"json_indent", indent}}}});
            const json m = json::parse(slurpFile(out.toStdString() + "/dataset.json"));
            for (const auto& o : m["objects"]) {
                const fs::path file =
                    out.toStdString() + "/" + o["labels"]["path"].get<std::string>();
                std::string bytes = slurpFile(file);
                gf::LabelData full = gf::readLabels(file);
                gf::LabelEditSpans sp;
                gf::LabelData skim = gf::skimJsonLabels(bytes, file.string(), &sp);
                QVERIFY(sp.spliceable);
                QCOMPARE(sp.views(), full.views.size());
                QVERIFY(skim.summary.identity.id == full.summary.identity.id);
                QVERIFY(skim.summary.counts == full.summary.counts);
                QCOMPARE(skim.summary.files.size(), full.summary.files.size());
                QVERIFY(skim.object == full.object);
                QCOMPARE(skim.candidates.size(), full.candidates.size());
                QVERIFY(!full.candidates.empty());
                for (std::size_t i = 0; i < full.candidates.size(); ++i) {
                    const auto &a = skim.candidates[i], &b = full.candidates[i];
                    QCOMPARE(a.id, b.id);
                    QCOMPARE(a.width, b.width);
                    QCOMPARE(a.mode, b.mode);
                    QVERIFY(a.freeApproaches == b.freeApproaches);
                    QCOMPARE(a.status, b.status);
                    QCOMPARE(a.metrics.size(), b.metrics.size());
                    for (const auto& [k, v] : b.metrics)
                        QVERIFY(std::isnan(v) ? std::isnan(a.metrics.at(k)) : a.metrics.at(k) == v);
                    QVERIFY(a.contacts.empty()); // geometry is the full reader's
                }
                QVERIFY(skim.reviewed == full.reviewed);
                QCOMPARE(skim.views.size(), full.views.size());
                for (std::size_t v = 0; v < full.views.size(); ++v) {
                    QCOMPARE(skim.views[v].index, full.views[v].index);
                    QCOMPARE(skim.views[v].files.png, full.views[v].files.png);
                    QCOMPARE(skim.views[v].noise, full.views[v].noise);
                    QVERIFY(skim.views[v].candidates == full.views[v].candidates);
                    QVERIFY(skim.views[v].status == full.views[v].status);
                    QVERIFY(skim.views[v].pixels.empty());
                }
                // Two reviews in a row: the first adds the history, the second extends it.
                for (int round = 0; round < 2; ++round) {
                    auto change = [&](gf::LabelData& d) {
                        for (std::size_t i = 0; i < d.candidates.size(); ++i) {
                            const bool prune = (i + std::size_t(round)) % 3 == 0;
                            d.candidates[i].status = prune ? "pruned" : "kept";
                            d.reviewed[i] = (i + std::size_t(round)) % 5 == 0;
                            d.summary.counts.pruned += prune ? 1 : 0;
                        }
                        d.summary.counts.kept =
                            d.summary.counts.candidates - d.summary.counts.pruned;
                        d.summary.counts.reviewed = 42 + round;
                        d.review.push_back(
                            {{"at", "2026-12-15T08:00:0" + std::to_string(round) + "Z"},
                             {"by", "t\u00e9ster \"q\""},
                             {"rules", json::array({"epsilon < 0.5"})},
                             {"counts", {{"kept", round}}}});
                    };
                    full.summary.counts.pruned = skim.summary.counts.pruned = 0;
                    change(full);
                    change(skim);
                    const fs::path expectFile = file.string() + ".expect";
                    gf::writeLabelFile(full, gf::LabelFormat::Json, expectFile, indent);
                    const std::string expect = slurpFile(expectFile);
                    fs::remove(expectFile);
                    gf::LabelEditSpans after;
                    const std::string got = gf::spliceJsonLabels(bytes, sp, skim, indent, &after);
                    QVERIFY2(got == expect, qPrintable(QString("%1, indent %2, round %3")
                                                           .arg(file.c_str())
                                                           .arg(indent)
                                                           .arg(round)));
                    // The spans of the result are where a fresh scan finds them.
                    gf::LabelEditSpans again;
                    gf::skimJsonLabels(got, file.string(), &again);
                    QCOMPARE(after.status.begin, again.status.begin);
                    QCOMPARE(after.status.end, again.status.end);
                    QCOMPARE(after.counts.end, again.counts.end);
                    QCOMPARE(after.review.begin, again.review.begin);
                    QCOMPARE(after.review.end, again.review.end);
                    QCOMPARE(after.viewStatus.back().end, again.viewStatus.back().end);
                    QCOMPARE(after.hash, again.hash);
                    QVERIFY(after.hasReview);
                    bytes = got;
                    sp = after;
                }
            }
        }
    }

    void skimRejectsMalformedLabelFilesClearly() {
        const QString out = dir("skim-bad");
        exportTo(out, "json");
        const fs::path file = out.toStdString() + "/" + labelRel(out, "cube");
        const std::string good = slurpFile(file);
        QVERIFY_THROWS_NO_EXCEPTION(gf::skimJsonLabels(good, "f.json"));
        auto expectError = [&](const std::string& bytes, const QString& what) {
            try {
                gf::skimJsonLabels(bytes, "f.json");
            } catch (const gf::IoError& e) {
                const QString msg = e.what();
                QVERIFY2(msg.startsWith("f.json: ") && msg.contains(what),
                         qPrintable(msg + " (expected " + what + ")"));
                return;
            }
            QFAIL(qPrintable("accepted: " + what));
        };
        // Truncated anywhere, also inside the skipped geometry.
        for (double f : {0.0, 0.1, 0.3, 0.5, 0.9, 0.999})
            expectError(good.substr(0, std::size_t(double(good.size()) * f)), "malformed");
        // A broken number inside the skipped contacts (same size: it could be a corrupted copy).
        std::string s = good;
        const std::size_t c = s.find("\"contacts\":[[[");
        QVERIFY(c != std::string::npos);
        const std::size_t digit = s.find_first_of("123456789", c + 14);
        s[digit] = 'x';
        expectError(s, "byte " + QString::number(digit));
        // A missing comma in the pixels, a bad literal in the visibility.
        s = good;
        const std::size_t px = s.find("\"pixels\":[[[");
        QVERIFY(px != std::string::npos);
        s[s.find(',', px + 12)] = ' ';
        expectError(s, "expected ',' or ']'");
        s = good;
        const std::size_t vis = s.find("true", s.find("\"visible\":"));
        s.replace(vis, 4, "tru3");
        expectError(s, "expected true");
        // A column shorter than the count, a missing key, text after the document.
        s = good;
        const std::size_t cnt = s.find("\"count\":");
        s.insert(cnt + 8, "1");
        expectError(s, "\"count\" says");
        s = good;
        s.replace(s.find("\"resume_key\""), 12, "\"resume_kez\"");
        expectError(s, "\"resume_key\" is missing");
        expectError(good + "{}", "text after the end");
        expectError("[]", "expected '{'");
        // Keys are decoded: an escaped letter is the key, a surrogate pair in an unknown key is
        // read over; a lone surrogate or an unknown escape letter is an error at its byte.
        s = good;
        s.replace(s.find("\"resume_key\""), 12, "\"\\u0072esume_\\u006bey\"");
        QVERIFY_THROWS_NO_EXCEPTION(gf::skimJsonLabels(s, "f.json"));
        QVERIFY_THROWS_NO_EXCEPTION(
            gf::skimJsonLabels("{\"\\ud83d\\ude00\\n\\/\":1," + good.substr(1), "f.json"));
        expectError("{\"\\ud800\":1," + good.substr(1), "byte 4: bad \\u escape");
        expectError("{\"\\udc00\":1," + good.substr(1), "byte 4: bad \\u escape");
        expectError("{\"\\ud800\\u0041\":1," + good.substr(1), "byte 4: bad \\u escape");
        expectError("{\"\\u00g0\":1," + good.substr(1), "byte 4: bad \\u escape");
        expectError("{\"\\q\":1," + good.substr(1), "byte 4: bad escape in a string");
        expectError("{\"\\", "unterminated string");
        // Deep nesting in an unknown member is rejected without exhausting the stack.
        s = good;
        s.insert(1, "\"x\":" + std::string(100000, '[') + ",");
        expectError(s, "malformed");
    }

    // The review's save edits label files in place; the files must be the writer's, HDF5 too
    // (rewritten whole), and a label file changed since the open must be refused.
    void reviewSaveEqualsTheWriterAndRefusesChangedLabels() {
        for (const char* labels : {"json", "hdf5"}) {
            const QString out = dir(QString("splice-save-%1").arg(labels));
            exportTo(out, labels);
            const std::string root = out.toStdString() + "/";
            const auto before = snapshot(root);
            gf::ReviewDataset ds = gf::ReviewDataset::open(root);
            const auto fmtOf =
                std::string(labels) == "json" ? gf::LabelFormat::Json : gf::LabelFormat::Hdf5;
            for (int round = 0; round < 2; ++round) {
                std::vector<gf::CandidateRef> mark, third;
                for (int o = 0; o < int(ds.objects().size()); ++o) {
                    mark.push_back({o, round});
                    for (int i = 0; i < int(ds.objects()[std::size_t(o)].state.size()); i += 3)
                        third.push_back({o, i});
                }
                if (round == 0)
                    ds.apply(ds.setPruned(third, true));
                else
                    ds.apply(ds.pruneWhere(ds.parseRule("views >= 1")));
                ds.apply(ds.setReviewed(mark, true));
                std::vector<gf::LabelData> expect;
                std::vector<gf::ReviewObject> objs = ds.objects();
                for (const auto& o : objs)
                    expect.push_back(gf::readLabels(root + o.label.path));
                gf::ReviewSaveOptions so;
                so.by = "tester";
                so.at = "2026-12-15T09:00:00Z";
                const auto res = ds.save(so);
                QCOMPARE(res.objects.size(), objs.size());
                for (std::size_t k = 0; k < objs.size(); ++k) {
                    gf::LabelData& d = expect[k];
                    const fs::path file = root + objs[k].label.path;
                    const gf::LabelData saved = gf::readLabels(file);
                    for (std::size_t i = 0; i < d.candidates.size(); ++i) {
                        d.candidates[i].status =
                            (objs[k].state[i] & gf::kReviewPruned) ? "pruned" : "kept";
                        d.reviewed[i] = (objs[k].state[i] & gf::kReviewReviewed) ? 1 : 0;
                    }
                    d.summary.counts = saved.summary.counts;
                    QVERIFY(saved.review.size() == std::size_t(round + 1));
                    d.review.push_back(saved.review.back());
                    const fs::path e = file.string() + ".expect";
                    gf::writeLabelFile(d, fmtOf, e, -1);
                    QVERIFY2(slurpFile(e) == slurpFile(file),
                             qPrintable(QString("%1 round %2").arg(file.c_str()).arg(round)));
                    fs::remove(e);
                    QCOMPARE(saved.summary.counts.pruned,
                             (long long)std::count_if(
                                 d.candidates.begin(), d.candidates.end(),
                                 [](const auto& c) { return c.status == "pruned"; }));
                }
                const auto bad = verifyDataset(out.toStdString());
                QVERIFY2(bad.empty(), bad.empty() ? "" : bad[0].c_str());
            }
            QVERIFY(snapshot(root) != before);
            // The whole labels after a save are the new file's.
            const auto fullAfter = ds.fullLabels(0);
            QCOMPARE(fullAfter->review.size(), std::size_t(2));

            // A label file changed in place (same size) since the open: refused, nothing written.
            gf::ReviewDataset stale = gf::ReviewDataset::open(root);
            stale.apply(stale.setPruned({{0, 0}}, !stale.pruned({0, 0})));
            const fs::path file0 = root + stale.objects()[0].label.path;
            std::string bytes = slurpFile(file0);
            const std::size_t at = bytes.size() / 2;
            bytes[at] = char(bytes[at] ^ 1);
            {
                std::ofstream f(file0, std::ios::binary | std::ios::trunc);
                f << bytes;
            }
            const auto onDisk = snapshot(root);
            bool refused = false;
            try {
                stale.save();
            } catch (const gf::IoError& e) {
                refused =
                    QString(e.what()).contains("changed on disk since the dataset was opened");
            }
            QVERIFY2(refused, labels);
            QVERIFY(snapshot(root) == onDisk);
        }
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
