// Sharded runs (docs/CLUSTER.md) with the real binary: `--shard K/N` exports the objects at
// positions K mod N of the sorted input list and records the shard in its manifest; `merge`
// combines shards into a dataset byte-identical to a single run (label files, images, manifest)
// for --jobs 1 and 2, JSON and HDF5 labels, shards of unequal size, empty shards and a shard with
// a failed object; it refuses mismatched configs, duplicated objects, missing, duplicated and
// incomplete shards, writing nothing; `status` names what is done, failed and missing, and the
// commands it prints finish the run.
#include "core/common/Sha256.h"
#include "core/mesh/Primitives.h"
#include "support/CliRun.h"
#include "support/DatasetReader.h"
#include "support/JsonSchema.h"

#include <QtTest>

using nlohmann::json;
using namespace gftest;

namespace {

json loadJson(const QString& p) {
    return json::parse(slurpFile(p.toStdString()));
}

void saveJson(const QString& p, const json& j) {
    writeText(p.toStdString(), j.dump(2));
}

/// Seven boxes of different sizes (two folders deep, so ids carry a folder) and, when asked, a
/// mesh that cannot load.
void makeInputs(const QString& dir, int n, bool withBroken) {
    QDir().mkpath(dir + "/sub");
    for (int i = 0; i < n; ++i)
        writeObj((dir + (i % 2 ? "/sub" : "") + QString("/box%1.obj").arg(i)).toStdString(),
                 gf::primitives::box(0.03 + 0.003 * i, 0.04 - 0.002 * i, 0.05, 2));
    if (withBroken)
        writeText((dir + "/broken.obj").toStdString(), "v 0 0 0\nf 1 2 3\n");
}

/// "" when the two datasets hold the same files with the same bytes (the lock and the timing
/// report aside), else the first difference.
QString compareDatasets(const QString& a, const QString& b) {
    const QStringList fa = datasetFiles(a), fb = datasetFiles(b);
    if (fa != fb)
        return "file lists differ:\n  " + fa.join(" ") + "\n  " + fb.join(" ");
    for (const QString& f : fa)
        if (slurpFile((a + "/" + f).toStdString()) != slurpFile((b + "/" + f).toStdString()))
            return f + " differs";
    return {};
}

QString schemaProblems(const json& doc) {
    SchemaChecker c(json::parse(slurpFile(GF_SOURCE_DIR "/docs/dataset.schema.json")));
    const auto p = c.check(doc);
    return p.empty() ? QString() : QString::fromStdString(p.front());
}

QStringList exportArgs(const QString& cfg, const QString& in, const QString& out, int jobs) {
    return {"--headless",          "--config", cfg, "--input", in, "--output", out, "--jobs",
            QString::number(jobs), "--quiet"};
}

} // namespace

class TestShardMerge : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;
    QString dir(const QString& name) { return tmp_.path() + "/" + name; }

    /// Shards 0 .. n-1 of `in` into base/K; returns their folders.
    QStringList runShards(const QString& cfg, const QString& in, const QString& base, int n,
                          int jobs, int expectFailedShard = -1) {
        QStringList dirs;
        for (int k = 0; k < n; ++k) {
            const QString out = base + "/" + QString::number(k);
            const Run r = runApp(exportArgs(cfg, in, out, jobs) +
                                 QStringList{"--shard", QString("%1/%2").arg(k).arg(n)});
            const int want = k == expectFailedShard ? 1 : 0;
            if (r.code != want)
                qWarning("shard %d: exit %d\n%s", k, r.code, qPrintable(r.err));
            dirs << out;
        }
        return dirs;
    }

private slots:
    void initTestCase() { QVERIFY(tmp_.isValid()); }

    void mergeEqualsSingleRun_data() {
        QTest::addColumn<int>("jobs");
        QTest::addColumn<QString>("labels");
        QTest::newRow("jobs 1, json") << 1 << "json";
        QTest::newRow("jobs 2, json") << 2 << "json";
        QTest::newRow("jobs 2, hdf5") << 2 << "hdf5";
    }

    // 8 inputs in 3 shards: 3, 3 and 2 objects. Sorted: box0 box2 box4 box6 broken sub/box1
    // sub/box3 sub/box5, so the broken mesh is in shard 1.
    void mergeEqualsSingleRun() {
        QFETCH(int, jobs);
        QFETCH(QString, labels);
        const QString tag = QString("eq-%1-%2").arg(jobs).arg(labels);
        const QString in = dir(tag + "-in");
        makeInputs(in, 7, true);
        const QString cfg = writeConfig(
            tmp_.path(), {{"export", {{"labels", labels.toStdString()}}}}, tag + ".json");
        Run r = runApp(exportArgs(cfg, in, dir(tag + "-single"), jobs));
        QCOMPARE(r.code, 1); // the broken mesh
        const QStringList shards = runShards(cfg, in, dir(tag + "-shards"), 3, jobs, 1);

        // Each shard owns positions K mod 3 of the sorted ids; unequal sizes.
        const json single = loadJson(dir(tag + "-single") + "/dataset.json");
        std::vector<std::string> all;
        for (const auto& o : single["objects"])
            all.push_back(o["id"]);
        all.push_back(single["failures"][0]["id"]);
        std::sort(all.begin(), all.end());
        QCOMPARE(int(all.size()), 8);
        QCOMPARE(all.front(), std::string("box0"));
        QCOMPARE(single["failures"][0]["id"].get<std::string>(), std::string("broken"));
        for (int k = 0; k < 3; ++k) {
            const json m = loadJson(shards[k] + "/dataset.json");
            QVERIFY(m.contains("shard"));
            QCOMPARE(m["shard"]["index"].get<int>(), k);
            QCOMPARE(m["shard"]["count"].get<int>(), 3);
            QCOMPARE(m["shard"]["inputs"].get<int>(), 8);
            std::vector<std::string> want;
            for (std::size_t i = std::size_t(k); i < all.size(); i += 3)
                want.push_back(all[i]);
            QCOMPARE(m["shard"]["ids"].get<std::vector<std::string>>(), want);
            QCOMPARE(int(m["objects"].size() + m["failures"].size()), int(want.size()));
            QVERIFY(m["complete"].get<bool>());
            QCOMPARE(schemaProblems(m), QString());
            const auto cmd = m["shard"]["command"].get<std::vector<std::string>>();
            QVERIFY(std::find(cmd.begin(), cmd.end(), "--jobs") == cmd.end());
            QVERIFY(std::find(cmd.begin(), cmd.end(), QString("%1/3").arg(k).toStdString()) !=
                    cmd.end());
        }
        QCOMPARE(loadJson(shards[1] + "/dataset.json")["failures"][0]["id"].get<std::string>(),
                 std::string("broken"));

        // Given in any order.
        const QString merged = dir(tag + "-merged");
        r = runApp({"merge", merged, shards[2], shards[0], shards[1]});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("failed in shard 1: broken: "), qPrintable(r.err));
        QCOMPARE(compareDatasets(dir(tag + "-single"), merged), QString());
        // The gripper's body mesh came along (export.gripper_mesh is on by default), with its
        // record: the size and SHA-256 of the file (verifyDataset checks every record).
        const json mesh =
            loadJson(merged + "/dataset.json")["grippers"]["parallel_jaw"]["body"]["mesh"];
        QCOMPARE(mesh["path"].get<std::string>(), std::string("gripper/parallel_jaw.obj"));
        const std::string meshBytes =
            slurpFile((merged + "/gripper/parallel_jaw.obj").toStdString());
        QVERIFY(meshBytes.size() > 100);
        QCOMPARE(mesh["size"].get<long long>(), (long long)meshBytes.size());
        QCOMPARE(mesh["sha256"].get<std::string>(), gf::sha256Hex(meshBytes));
        QVERIFY(!loadJson(merged + "/dataset.json").contains("shard"));
        QCOMPARE(schemaProblems(loadJson(merged + "/dataset.json")), QString());
        QCOMPARE(verifyDataset(merged.toStdString()), std::vector<std::string>());
        QVERIFY(temporaries(merged).isEmpty());

        // Merging again into the same folder keeps the objects in place and the same bytes.
        r = runApp({"merge", merged, shards[0], shards[1], shards[2]});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("7 objects already in place"), qPrintable(r.err));
        QCOMPARE(compareDatasets(dir(tag + "-single"), merged), QString());

        // A damaged mesh in the merged folder is replaced from the shard; a damaged one in a
        // shard is refused, naming it, and the merged dataset stays as it was.
        const QString mergedMesh = merged + "/gripper/parallel_jaw.obj";
        QFile::remove(mergedMesh); // (a hard link to the shard's: break it first)
        std::string damaged = meshBytes;
        damaged[damaged.find("\nv ") + 4] ^= 1;
        writeText(mergedMesh.toStdString(), damaged);
        QVERIFY(!verifyDataset(merged.toStdString()).empty());
        r = runApp({"merge", merged, shards[0], shards[1], shards[2]});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(compareDatasets(dir(tag + "-single"), merged), QString());
        QCOMPARE(verifyDataset(merged.toStdString()), std::vector<std::string>());
        const QString shardMesh = shards[0] + "/gripper/parallel_jaw.obj";
        QFile::remove(mergedMesh);
        QVERIFY(QFile::copy(shardMesh, mergedMesh)); // unlink the merged copy from the shard's
        QFile::remove(shardMesh);
        writeText(shardMesh.toStdString(), damaged);
        r = runApp({"merge", merged, shards[0], shards[1], shards[2]});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("shard 0 (") &&
                     r.err.contains("the gripper mesh gripper/parallel_jaw.obj is missing or does "
                                    "not match the manifest's size and SHA-256") &&
                     r.err.contains("nothing was written"),
                 qPrintable(r.err));
        QCOMPARE(compareDatasets(dir(tag + "-single"), merged), QString());
    }

    // More shards than objects: the empty ones are valid, complete datasets.
    void emptyShards() {
        const QString in = dir("empty-in");
        makeInputs(in, 2, false);
        const QString cfg = writeConfig(tmp_.path(), {}, "empty.json");
        QCOMPARE(runApp(exportArgs(cfg, in, dir("empty-single"), 1)).code, 0);
        const QStringList shards = runShards(cfg, in, dir("empty-shards"), 4, 1);
        for (int k : {2, 3}) {
            const json m = loadJson(shards[k] + "/dataset.json");
            QVERIFY(m["complete"].get<bool>());
            QVERIFY(m["objects"].empty());
            QVERIFY(m["shard"]["ids"].empty());
            QCOMPARE(m["totals"]["objects"].get<int>(), 0);
            QCOMPARE(schemaProblems(m), QString());
        }
        Run r = runApp({"status", dir("empty-shards/2")});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.contains("shard 2/4  complete  0 done, 0 failed, 0 missing"),
                 qPrintable(r.out));
        r = runApp({"merge", dir("empty-merged"), shards[0], shards[1], shards[2], shards[3]});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(compareDatasets(dir("empty-single"), dir("empty-merged")), QString());
    }

    void shardArgumentsAreChecked_data() {
        QTest::addColumn<QString>("value");
        QTest::addColumn<QString>("message");
        QTest::newRow("K = N") << "3/3"
                               << "--shard 3/3: K must be in 0 .. 2";
        QTest::newRow("no N") << "3"
                              << "--shard expects K/N";
        QTest::newRow("N = 0") << "0/0"
                               << "--shard 0/0: N 0 is out of range";
        QTest::newRow("negative K") << "-1/4"
                                    << "--shard -1/4: K -1 is out of range";
        QTest::newRow("not a number") << "a/4"
                                      << "--shard a/4: K expects an integer";
        QTest::newRow("trailing") << "1/4x"
                                  << "--shard 1/4x: N expects an integer";
    }

    void shardArgumentsAreChecked() {
        QFETCH(QString, value);
        QFETCH(QString, message);
        const QString out = dir("badshard");
        const Run r = runApp({"--headless", "--output", out, "--shard", value});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(message), qPrintable(r.err));
        QVERIFY(!QFile::exists(out));
    }

    // Every refusal names the shard (and object) at fault, exits 2 and writes nothing.
    void mergeRefusesWhatCannotBeMerged() {
        const QString in = dir("ref-in");
        makeInputs(in, 4, false);
        const QString cfg = writeConfig(tmp_.path(), {}, "ref.json");
        const QStringList shards = runShards(cfg, in, dir("ref-shards"), 2, 1);
        const QString out = dir("ref-out");
        auto refused = [&](const QStringList& dirs, const QString& message) {
            const Run r = runApp(QStringList{"merge", out} + dirs);
            if (r.code != 2 || !r.err.contains(message))
                return QString("exit %1, expected 2 and \"%2\":\n%3")
                    .arg(r.code)
                    .arg(message, r.err);
            if (QFile::exists(out))
                return QString("the refused merge wrote %1").arg(out);
            return QString();
        };
        // Missing shard.
        QCOMPARE(refused({shards[0]}, "missing shard 1 of 2"), QString());
        // The same shard twice.
        QCOMPARE(refused({shards[0], shards[0], shards[1]},
                         "shard 0 is given twice: " + shards[0] + " and " + shards[0]),
                 QString());
        // Another config (the key that differs is named).
        const QString cfg2 = writeConfig(tmp_.path(), {{"sampling", {{"seed", 7}}}}, "ref2.json");
        QCOMPARE(
            runApp(exportArgs(cfg2, in, dir("ref-seed7"), 1) + QStringList{"--shard", "1/2"}).code,
            0);
        QCOMPARE(refused({shards[0], dir("ref-seed7")},
                         "shard 1 (" + dir("ref-seed7") +
                             ") was exported with another config than shard 0 (" + shards[0] +
                             ") (sampling.seed: 7 vs 0)"),
                 QString());
        // A duplicated object: shard 1 of an input list where box0 sorts second.
        const QString in2 = dir("ref-in2");
        makeInputs(in2, 4, false);
        writeObj((in2 + "/a.obj").toStdString(), gf::primitives::box(0.04, 0.04, 0.04));
        QCOMPARE(
            runApp(exportArgs(cfg, in2, dir("ref-dup"), 1) + QStringList{"--shard", "1/2"}).code,
            0);
        QCOMPARE(refused({shards[0], dir("ref-dup")}, "object box0 is in shard 0 (" + shards[0] +
                                                          ") and in shard 1 (" + dir("ref-dup") +
                                                          ")"),
                 QString());
        QCOMPARE(refused({shards[0], dir("ref-dup")}, "was cut from another input list"),
                 QString());
        // Different shard counts.
        QCOMPARE(
            runApp(exportArgs(cfg, in, dir("ref-of3"), 1) + QStringList{"--shard", "1/3"}).code, 0);
        QCOMPARE(refused({shards[0], dir("ref-of3")},
                         "is shard 1 of 3 but shard 0 (" + shards[0] + ") is one of 2"),
                 QString());
        // An incomplete shard (interrupted: complete false, one object not listed).
        const QString cut = dir("ref-cut");
        QVERIFY(QDir().mkpath(cut));
        for (const QString& f : datasetFiles(shards[1])) {
            QDir().mkpath(QFileInfo(cut + "/" + f).path());
            QVERIFY(QFile::copy(shards[1] + "/" + f, cut + "/" + f));
        }
        json m = loadJson(cut + "/dataset.json");
        m["complete"] = false;
        const std::string dropped = m["objects"][0]["id"];
        m["objects"].erase(0);
        saveJson(cut + "/dataset.json", m);
        QCOMPARE(refused({shards[0], cut}, "shard 1 (" + cut +
                                               ") is incomplete (1 of 2 objects "
                                               "accounted for; missing: " +
                                               QString::fromStdString(dropped)),
                 QString());
        // Another build (the generator version differs).
        m = loadJson(cut + "/dataset.json");
        m["complete"] = true;
        m["objects"] = loadJson(shards[1] + "/dataset.json")["objects"];
        m["generator"]["version"] = "0.0.1";
        saveJson(cut + "/dataset.json", m);
        QCOMPARE(refused({shards[0], cut}, "shard 1 (" + cut +
                                               ") was made by graspforge 0.0.1, "
                                               "shard 0 (" +
                                               shards[0] + ") by graspforge "),
                 QString());
        // Not a shard at all.
        QCOMPARE(runApp(exportArgs(cfg, in, dir("ref-plain"), 1)).code, 0);
        QCOMPARE(refused({dir("ref-plain")}, "not a shard"), QString());
        // A folder that never ran.
        QCOMPARE(refused({shards[0], dir("ref-nothing")}, dir("ref-nothing")), QString());
        // The output may not be a shard.
        Run r = runApp({"merge", shards[1], shards[0], shards[1]});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("is one of the shards"), qPrintable(r.err));
        // --dry-run writes nothing, and says ready.
        r = runApp({"merge", "--dry-run", out, shards[0], shards[1]});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(r.err.contains("2 shards are ready to merge"));
        QVERIFY(!QFile::exists(out));
        r = runApp({"merge", "--dry-run", out, shards[0]});
        QCOMPARE(r.code, 2);
        QVERIFY(r.out.contains("missing shard 1 of 2"));
        QVERIFY(!QFile::exists(out));
    }

    // A shard file that no longer matches its record stops the merge, naming it (exit 1).
    void mergeRefusesDamagedShards() {
        const QString in = dir("dmg-in");
        makeInputs(in, 2, false);
        const QString cfg = writeConfig(tmp_.path(), {}, "dmg.json");
        const QStringList shards = runShards(cfg, in, dir("dmg-shards"), 2, 1);
        const json m = loadJson(shards[1] + "/dataset.json");
        const std::string id = m["objects"][0]["id"];
        const std::string image = m["objects"][0]["images"][0];
        {
            std::string bytes = slurpFile((shards[1] + "/").toStdString() + image);
            bytes[bytes.size() / 2] ^= 0x55;
            writeText((shards[1] + "/").toStdString() + image, bytes);
        }
        const Run r = runApp({"merge", dir("dmg-out"), shards[0], shards[1]});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains(QString::fromStdString("shard 1 (" + shards[1].toStdString() +
                                                       "): object " + id + ": " + image +
                                                       " does not match")),
                 qPrintable(r.err));
        QVERIFY(r.err.contains("rerun that shard with --resume"));
        QCOMPARE(loadJson(dir("dmg-out") + "/dataset.json")["complete"].get<bool>(), false);
        QVERIFY(temporaries(dir("dmg-out")).isEmpty());
    }

    // status on the cluster layout: a shard never run, an interrupted one, a failed object; the
    // commands it prints finish the run, after which the merge equals a single run.
    void statusNamesWhatIsLeftAndItsCommandsFinishTheRun() {
        const QString in = dir("st-in");
        makeInputs(in, 5, true); // sorted: box0 box2 box4 broken sub/box1 sub/box3
        const QString cfg = writeConfig(tmp_.path(), {}, "st.json");
        const QString root = dir("st-out");
        QCOMPARE(
            runApp(exportArgs(cfg, in, root + "/shards/0", 1) + QStringList{"--shard", "0/3"}).code,
            1); // holds the broken mesh
        QCOMPARE(
            runApp(exportArgs(cfg, in, root + "/shards/1", 1) + QStringList{"--shard", "1/3"}).code,
            0);
        // Shard 1 was interrupted after its first object.
        json m = loadJson(root + "/shards/1/dataset.json");
        m["complete"] = false;
        const std::string lost = m["objects"][1]["id"];
        m["objects"].erase(1);
        saveJson(root + "/shards/1/dataset.json", m);

        Run r = runApp({"status", root});
        QCOMPARE(r.code, 3);
        QVERIFY2(r.out.contains("shard 0/3  complete  1 done, 1 failed, 0 missing"),
                 qPrintable(r.out));
        QVERIFY(r.out.contains("    failed: broken: "));
        QVERIFY2(r.out.contains("shard 1/3  incomplete  1 done, 0 failed, 1 missing"),
                 qPrintable(r.out));
        QVERIFY(r.out.contains("    missing: " + QString::fromStdString(lost)));
        QVERIFY(r.out.contains("shard 2/3  not given"));
        QVERIFY(r.out.contains("plus --only 0,1,2"));
        // One command per shard to rerun, runnable as printed.
        QStringList commands;
        for (const QString& line : r.out.split('\n'))
            if (line.startsWith("  ") && line.contains(" --headless "))
                commands << line.trimmed();
        QCOMPARE(commands.size(), 3);
        QVERIFY(commands[2].contains("--output " + root + "/shards/2 --shard 2/3 --resume"));
        // merge --dry-run reports the same.
        r = runApp({"merge", "--dry-run", root + "/dataset", root + "/shards/0", root + "/shards/1",
                    root + "/shards/2"});
        QCOMPARE(r.code, 2);
        QVERIFY(r.out.contains("shard 1/3  incomplete"));

        // Fix the broken mesh, run what status printed.
        writeObj((in + "/broken.obj").toStdString(), gf::primitives::box(0.05, 0.03, 0.04));
        for (const QString& c : commands) {
            const Run x = runProgram("bash", {"-c", c + " --quiet"});
            QVERIFY2(x.code == 0, qPrintable(c + "\n" + x.err));
        }
        r = runApp({"status", root});
        QVERIFY2(r.code == 0, qPrintable(r.out));
        QVERIFY(!r.out.contains("rerun"));
        r = runApp({"merge", root + "/dataset", root + "/shards/0", root + "/shards/1",
                    root + "/shards/2"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(runApp(exportArgs(cfg, in, dir("st-single"), 2)).code, 0);
        QCOMPARE(compareDatasets(dir("st-single"), root + "/dataset"), QString());
        // A merged dataset's status is a dataset's.
        r = runApp({"status", root + "/dataset"});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.startsWith("dataset  complete  6 done, 0 failed"), qPrintable(r.out));
    }

    // A killed single run: its manifest (refreshed at most every 30 s; a resumed run starts from
    // an empty one) lists fewer objects than are finished. status counts the label files present
    // (nested ids too, temporaries not); a complete manifest is taken as it is.
    void statusOfAKilledPlainRunCountsItsLabelFiles() {
        const QString in = dir("kp-in");
        makeInputs(in, 3, false);
        const QString cfg = writeConfig(tmp_.path(), {}, "kp.json");
        const QString out = dir("kp-out");
        QCOMPARE(runApp(exportArgs(cfg, in, out, 1)).code, 0);
        QVERIFY(QFileInfo::exists(out + "/labels/sub/box1.json"));
        Run r = runApp({"status", out});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.startsWith("dataset  complete  3 done, 0 failed"), qPrintable(r.out));
        json m = loadJson(out + "/dataset.json");
        m["complete"] = false;
        m["objects"] = json::array({m["objects"][0]});
        saveJson(out + "/dataset.json", m);
        writeText((out + "/labels/box7.json.tmp.999").toStdString(), "{");
        r = runApp({"status", out});
        QCOMPARE(r.code, 3);
        QVERIFY2(r.out.startsWith("dataset  incomplete  3 done, 0 failed"), qPrintable(r.out));
        QVERIFY2(r.out.contains("2 of them finished after the manifest was last written"),
                 qPrintable(r.out));
        m["complete"] = true;
        saveJson(out + "/dataset.json", m);
        r = runApp({"status", out});
        QVERIFY2(r.out.startsWith("dataset  complete  1 done, 0 failed"), qPrintable(r.out));
    }

    // --single-json after the merge is export-json's document.
    void mergeWritesTheSingleJsonOnRequest() {
        const QString in = dir("sj-in");
        makeInputs(in, 3, false);
        const QString cfg = writeConfig(tmp_.path(), {}, "sj.json");
        const QStringList shards = runShards(cfg, in, dir("sj-shards"), 2, 1);
        Run r = runApp(
            {"merge", dir("sj-merged"), shards[0], shards[1], "--single-json", dir("sj-single")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        r = runApp({"export-json", dir("sj-merged"), dir("sj-export")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(slurpFile((dir("sj-single") + "/dataset.json").toStdString()),
                 slurpFile((dir("sj-export") + "/dataset.json").toStdString()));
        QCOMPARE(loadJson(dir("sj-single") + "/dataset.json")["objects"].size(), std::size_t(3));
    }
};

QTEST_GUILESS_MAIN(TestShardMerge)
#include "test_shard_merge.moc"
