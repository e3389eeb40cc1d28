// The real thing on the one-node Slurm cluster of tests/cluster/slurm_local.sh: the built
// graspforge, packaging/slurm/submit.sh with 3 shards of 12 analytic objects (boxes, spheres,
// cylinders of several sizes, one of them unloadable), the shard array and the dependent merge
// job. The merged dataset equals a single run byte for byte, the failed object is reported by
// the merge, the logs follow docs/CLUSTER.md's layout, `graspforge status` of the output says
// what is left, and the harness stopped every daemon it started.
#include "cluster/SlurmHarness.h"
#include "core/mesh/Primitives.h"
#include "support/CliRun.h"

#include <QtTest>

using gf::test::readTextFile;
using gf::test::runInLocalSlurm;
using namespace gftest;

namespace {

/// "" when both datasets hold the same files with the same bytes (lock and timings aside).
QString compareDatasets(const QString& a, const QString& b) {
    const QStringList fa = datasetFiles(a), fb = datasetFiles(b);
    if (fa.isEmpty())
        return a + " holds no file";
    if (fa != fb)
        return "file lists differ:\n  " + fa.join(" ") + "\n  " + fb.join(" ");
    for (const QString& f : fa) {
        QFile x(a + "/" + f), y(b + "/" + f);
        if (!x.open(QIODevice::ReadOnly) || !y.open(QIODevice::ReadOnly) ||
            x.readAll() != y.readAll())
            return f + " differs";
    }
    return {};
}

} // namespace

class TestSlurmE2e : public QObject {
    Q_OBJECT
    QTemporaryDir work_;

private slots:
    void initTestCase() { QVERIFY(work_.isValid()); }

    void shardedExportOnSlurmEqualsASingleRun() {
        const QString meshes = work_.filePath("meshes");
        QVERIFY(QDir().mkpath(meshes + "/round"));
        for (int i = 0; i < 4; ++i) {
            writeObj(QString("%1/box%2.obj").arg(meshes).arg(i).toStdString(),
                     gf::primitives::box(0.03 + 0.004 * i, 0.04, 0.05 - 0.003 * i, 2));
            writeObj(QString("%1/round/sphere%2.obj").arg(meshes).arg(i).toStdString(),
                     gf::primitives::sphere(0.02 + 0.003 * i, 2));
        }
        for (int i = 0; i < 3; ++i)
            writeObj(QString("%1/round/cylinder%2.obj").arg(meshes).arg(i).toStdString(),
                     gf::primitives::cylinder(0.02 + 0.004 * i, 0.06, 24));
        writeText((meshes + "/broken.obj").toStdString(), "v 0 0 0\nf 1 2 3\n");
        const QString cfg = writeConfig(work_.path(), {{"sampling", {{"count", 150}}},
                                                       {"selection", {{"max_candidates", 40}}}});
        const QString out = work_.filePath("out");

        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("GRASPFORGE", GF_APP_PATH);
        const auto run = runInLocalSlurm({GF_SOURCE_DIR "/packaging/slurm/submit.sh", "--config",
                                          cfg, "--input", meshes, "--output", out, "--shards", "3",
                                          "--cpus", "1", "--wait", "--timeout", "240"},
                                         env, 300);
        QVERIFY2(run.exitCode == 0, qPrintable(run.describe()));
        QVERIFY2(run.cleanedUp(), qPrintable(run.describe()));
        QVERIFY2(run.out.contains("ARRAY_JOB_ID=") && run.out.contains("MERGE_JOB_ID="),
                 qPrintable(run.describe()));

        // Layout: three shards, their logs, the merge's log and the merged dataset.
        for (int k = 0; k < 3; ++k) {
            QVERIFY(QFile::exists(QString("%1/shards/%2/dataset.json").arg(out).arg(k)));
            const QString log = readTextFile(QString("%1/logs/shard-%2.log").arg(out).arg(k));
            QVERIFY2(log.contains(QString("=== graspforge shard %1/3").arg(k)), qPrintable(log));
        }
        const QString mergeLog = readTextFile(out + "/logs/merge.log");
        QVERIFY2(mergeLog.contains("graspforge: merged 3 shards: 11 objects, 1 failed"),
                 qPrintable(mergeLog));
        QVERIFY2(mergeLog.contains(": broken: "), qPrintable(mergeLog));

        // The same inputs in one run.
        const Run single = runApp({"--headless", "--config", cfg, "--input", meshes, "--output",
                                   work_.filePath("single"), "--jobs", "2", "--quiet"});
        QCOMPARE(single.code, 1); // the broken mesh
        QCOMPARE(compareDatasets(work_.filePath("single"), out + "/dataset"), QString());

        // status of the cluster folder: every shard complete, the failed object named.
        const Run st = runApp({"status", out});
        QCOMPARE(st.code, 1);
        QVERIFY2(st.out.contains("    failed: broken: "), qPrintable(st.out));
        QCOMPARE(st.out.count("  complete  "), 3);
    }
};

QTEST_GUILESS_MAIN(TestSlurmE2e)
#include "test_slurm_e2e.moc"
