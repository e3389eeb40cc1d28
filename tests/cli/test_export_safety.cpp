// No kill, second run or full disk can cost good data (docs/DATASET.md, "Safety"), with real
// processes: the output lock (a second run is refused naming the holder's PID; a dead run's lock
// is taken over), kill -9 at seeded random moments of a resume-after-reseed run and Ctrl-C, each
// followed by a check of every file the manifest references against its record; resume redoing
// objects whose files were deleted or changed; a resume key independent of the input index;
// stale temporaries; a full disk and a read-only output (exit 1, summary, no partial files); a
// config whose views cannot fit in memory refused before starting; views streamed.
#include "core/mesh/Primitives.h"
#include "support/CliRun.h"
#include "support/DatasetReader.h"

#include <QtTest>

#include <csignal>
#include <random>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

using nlohmann::json;
using namespace gftest;

namespace {

json loadJson(const QString& p) {
    return json::parse(slurpFile(p.toStdString()));
}

/// A small tmpfs mounted for one test and unmounted when it ends (whatever happens).
struct TmpfsMount {
    QString path;
    bool mounted = false;
    TmpfsMount(const QString& p, const char* options) : path(p) {
        QDir().mkpath(p);
        mounted = ::mount("tmpfs", p.toLocal8Bit().constData(), "tmpfs", 0, options) == 0;
    }
    bool remountReadOnly() {
        return ::mount("tmpfs", path.toLocal8Bit().constData(), "tmpfs", MS_REMOUNT | MS_RDONLY,
                       nullptr) == 0;
    }
    ~TmpfsMount() {
        if (mounted)
            ::umount2(path.toLocal8Bit().constData(), MNT_DETACH);
    }
};

void makeObjects(const QString& dir, int n) {
    QDir().mkpath(dir);
    for (int i = 0; i < n; ++i)
        writeObj((dir + QString("/o%1.obj").arg(i)).toStdString(),
                 gf::primitives::box(0.03 + 0.003 * i, 0.04, 0.05, 2));
}

QString consistency(const QString& out) {
    if (!QFile::exists(out + "/dataset.json"))
        return {};
    const std::string text = slurpFile((out + "/dataset.json").toStdString());
    if (!json::accept(text))
        return "dataset.json is not valid JSON";
    const auto problems = verifyDataset(out.toStdString());
    return problems.empty() ? QString() : QString::fromStdString(problems.front());
}

} // namespace

class TestExportSafety : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;
    QString dir(const QString& name) { return tmp_.path() + "/" + name; }

private slots:
    void secondRunIsRefusedAndDeadLocksAreTakenOver() {
        const QString in = dir("lock-in"), out = dir("lock-out");
        makeObjects(in, 12);
        const QString cfg = writeConfig(tmp_.path(), {{"render", {{"views", 6}}}}, "lock.json");
        QProcess first;
        first.setProcessEnvironment(headlessEnv());
        first.start(GF_APP_PATH,
                    {"--headless", "--config", cfg, "--input", in, "--output", out, "--jobs", "1"});
        QVERIFY(first.waitForStarted());
        const QString pid = QString::number(first.processId());
        QTRY_VERIFY_WITH_TIMEOUT(
            QString::fromStdString(slurpFile((out + "/.graspforge/lock").toStdString()))
                .startsWith(pid + " "),
            60000);
        // Frozen while it holds the lock, so that on a fast machine it cannot finish (and release
        // the lock) before the second run tries it.
        QCOMPARE(::kill(pid_t(first.processId()), SIGSTOP), 0);
        QCOMPARE(first.state(), QProcess::Running);
        const Run second =
            runApp({"--headless", "--config", cfg, "--input", in, "--output", out, "--quiet"});
        QCOMPARE(second.code, 2);
        QVERIFY2(second.err.contains("in use by another graspforge run") &&
                     second.err.contains("PID " + pid),
                 qPrintable(second.err));
        first.kill(); // the holder dies without a word: its lock must not outlive it
        first.waitForFinished();
        const Run third =
            runApp({"--headless", "--config", cfg, "--input", in, "--output", out, "--resume"});
        QVERIFY2(third.code == 0, qPrintable(third.err));
        QVERIFY2(third.err.contains("took over the lock of an earlier run (PID " + pid + ")"),
                 qPrintable(third.err));
        QVERIFY(consistency(out).isEmpty());
        // A lock file naming a process that is gone (not even a graspforge) is taken over too.
        QProcess gone;
        gone.start("/bin/sleep", {"0.1"});
        QVERIFY(gone.waitForStarted());
        const QString deadPid = QString::number(gone.processId());
        QVERIFY(gone.waitForFinished());
        writeText((out + "/.graspforge/lock").toStdString(), deadPid.toStdString() + " host\n");
        const Run fourth =
            runApp({"--headless", "--config", cfg, "--input", in, "--output", out, "--resume"});
        QVERIFY2(fourth.code == 0 && fourth.err.contains("(PID " + deadPid + ")"),
                 qPrintable(fourth.err));
    }

    void killsDuringAResumeAfterReseedNeverPairStaleFiles() {
        const QString in = dir("kill-in"), out = dir("kill-out"), fresh = dir("kill-fresh");
        makeObjects(in, 5);
        const QString cfg = writeConfig(tmp_.path(), {{"render", {{"views", 3}}}}, "kill.json");
        const QStringList base = {"--headless", "--config", cfg, "--input", in, "--output", out};
        QElapsedTimer clock;
        clock.start();
        Run r = runApp(QStringList(base) << "--seed"
                                         << "1"
                                         << "--quiet");
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const qint64 full = std::max<qint64>(clock.elapsed(), 200);
        // Reseed and resume, killed at seeded random moments; after each kill, the manifest on
        // disk (whichever run wrote it) references only files that match their records.
        std::mt19937 rng(20261215);
        std::uniform_int_distribution<qint64> when(0, full);
        for (int k = 0; k < 24; ++k) {
            QProcess p;
            p.setProcessEnvironment(headlessEnv());
            p.start(GF_APP_PATH, QStringList(base)
                                     << "--seed"
                                     << "2"
                                     << "--resume"
                                     << "--jobs" << QString::number(1 + k % 2) << "--quiet");
            QVERIFY(p.waitForStarted());
            QThread::msleep(static_cast<unsigned long>(when(rng)));
            const bool interrupt = k % 6 == 5; // some Ctrl-C among the kills
            ::kill(pid_t(p.processId()), interrupt ? SIGINT : SIGKILL);
            QVERIFY(p.waitForFinished(60000));
            const QString problem = consistency(out);
            QVERIFY2(problem.isEmpty(), qPrintable(QString("after kill %1: ").arg(k) + problem));
            if (interrupt && p.exitStatus() == QProcess::NormalExit && p.exitCode() == 130) {
                const json m = loadJson(out + "/dataset.json");
                QCOMPARE(m["complete"].get<bool>(), false);
            }
        }
        r = runApp(QStringList(base) << "--seed"
                                     << "2"
                                     << "--resume"
                                     << "--quiet");
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(consistency(out).isEmpty());
        QVERIFY(loadJson(out + "/dataset.json")["complete"].get<bool>());
        QVERIFY(temporaries(out).isEmpty());
        // ... and the result is exactly a fresh run with the new seed.
        r = runApp({"--headless", "--config", cfg, "--input", in, "--output", fresh, "--seed", "2",
                    "--quiet"});
        QCOMPARE(r.code, 0);
        QCOMPARE(datasetFiles(out), datasetFiles(fresh));
        for (const QString& f : datasetFiles(out))
            QVERIFY2(slurpFile((out + "/" + f).toStdString()) ==
                         slurpFile((fresh + "/" + f).toStdString()),
                     qPrintable(f));
    }

    void resumeRedoesObjectsWhoseFilesChangedOrVanished() {
        const QString in = dir("res-in"), out = dir("res-out");
        makeObjects(in, 4);
        const QString cfg = writeConfig(tmp_.path(), {}, "res.json");
        const QStringList args = {"--headless", "--config", cfg, "--input", in, "--output", out};
        QCOMPARE(runApp(args).code, 0);
        const std::string before = slurpFile((out + "/dataset.json").toStdString());
        QVERIFY(QFile::remove(out + "/depth/o1/0001.png"));
        writeText((out + "/depth/o2/0000.png").toStdString(), "not the image it was");
        const Run r = runApp(QStringList(args) << "--resume");
        QVERIFY2(r.code == 0 && r.err.contains("(2 resumed)"), qPrintable(r.err));
        QVERIFY(consistency(out).isEmpty());
        QVERIFY(slurpFile((out + "/dataset.json").toStdString()) == before);
    }

    void resumeKeyDoesNotDependOnTheInputIndex() {
        const QString in = dir("idx-in"), out = dir("idx-out");
        makeObjects(in, 4);
        const QString cfg = writeConfig(tmp_.path(), {}, "idx.json");
        const QStringList args = {"--headless", "--config", cfg, "--input", in, "--output", out};
        QCOMPARE(runApp(args).code, 0);
        writeObj((in + "/000first.obj").toStdString(), gf::primitives::box(0.05, 0.05, 0.05, 2));
        const Run r = runApp(QStringList(args) << "--resume");
        QVERIFY2(r.code == 0 && r.err.contains("5 of 5 objects exported (4 resumed)"),
                 qPrintable(r.err));
    }

    void staleTemporariesAreRemoved() {
        const QString out = dir("stale-out");
        const QString cfg = writeConfig(tmp_.path(), {}, "stale.json");
        QCOMPARE(runApp({"--headless", "--config", cfg, "--output", out, "--quiet"}).code, 0);
        writeText((out + "/depth/cube/0000.png.tmp.999999").toStdString(), "partial");
        writeText((out + "/labels/cube.json.tmp.123456").toStdString(), "{\"partial");
        writeText((out + "/dataset.json.tmp.4242").toStdString(), "{");
        const Run r = runApp({"--headless", "--config", cfg, "--output", out, "--resume"});
        QVERIFY2(r.code == 0 && r.err.contains("removed 3 temporary files"), qPrintable(r.err));
        QVERIFY(temporaries(out).isEmpty());
    }

    void fullDiskIsAnIoFailure() {
        const QString mnt = dir("small-disk");
        TmpfsMount disk(mnt, "size=256k");
        const QString out = mnt + "/out";
        const QString cfg = writeConfig(
            tmp_.path(),
            {{"render", {{"views", 12}}}, {"camera", {{"width", 640}, {"height", 480}}}},
            "full.json");
        Run r;
        if (disk.mounted) {
            r = runApp({"--headless", "--config", cfg, "--output", out, "--jobs", "2"});
        } else {
            // No mount here: the same failure through a file size limit (EFBIG).
            r = runProgram("/bin/bash", {"-c", QString("ulimit -f 64; exec '%1' --headless "
                                                       "--config '%2' --output '%3' --jobs 2")
                                                   .arg(GF_APP_PATH, cfg, out)});
        }
        QCOMPARE(r.code, 1);
        QVERIFY2(
            r.err.contains("writing the output failed") &&
                (r.err.contains("No space left on device") || r.err.contains("File too large")),
            qPrintable(r.err));
        QVERIFY2(r.err.contains("objects exported"), qPrintable(r.err)); // the summary
        QVERIFY2(temporaries(out).isEmpty(), qPrintable(temporaries(out).join(", ")));
        QVERIFY(consistency(out).isEmpty());
        if (QFile::exists(out + "/dataset.json")) {
            const json m = loadJson(out + "/dataset.json");
            QCOMPARE(m["complete"].get<bool>(), false);
        }
    }

    void readOnlyOutputIsAnIoFailure() {
        const QString mnt = dir("ro-disk");
        TmpfsMount disk(mnt, "size=4m");
        QString out;
        if (disk.mounted) {
            QDir().mkpath(mnt + "/existing");
            QVERIFY(disk.remountReadOnly());
            out = mnt + "/existing";
        } else {
            out = "/sys/graspforge-output"; // not writable even for root
        }
        const Run r = runApp(
            {"--headless", "--config", writeConfig(tmp_.path(), {}, "ro.json"), "--output", out});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains(out) &&
                     (r.err.contains("Read-only file system") || r.err.contains("not permitted")) &&
                     r.err.contains("0 of 3 objects exported"),
                 qPrintable(r.err));
    }

    void viewsThatCannotFitAreRefusedBeforeStarting() {
        const QString in = dir("huge-in"), out = dir("huge-out");
        makeObjects(in, 40);
        const Run r = runApp({"--headless", "--config",
                              writeConfig(tmp_.path(),
                                          {{"camera", {{"width", 8192}, {"height", 8192}}},
                                           {"export", {{"points", true}, {"exr", true}}}},
                                          "huge.json"),
                              "--input", in, "--output", out, "--jobs", "40"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("8192x8192") && r.err.contains("available") &&
                     r.err.contains("--jobs"),
                 qPrintable(r.err));
        QVERIFY(!QFile::exists(out)); // refused before anything was written
    }

    void viewsAreStreamed() {
        // 2000 views of 320x240 would hold ~1.2 GB of depth images if views were kept; streamed,
        // the peak memory stays that of a 20-view run.
        auto peak = [&](int views) {
            const QString out = dir(QString("stream-%1").arg(views));
            const Run r = runApp({"--headless", "--config",
                                  writeConfig(tmp_.path(),
                                              {{"render", {{"views", views}}},
                                               {"selection", {{"max_candidates", 20}}},
                                               {"camera", {{"width", 320}, {"height", 240}}}},
                                              QString("stream-%1.json").arg(views)),
                                  "--input", dir("stream-in"), "--output", out, "--quiet"});
            if (r.code != 0)
                return -1.0;
            const json m = loadJson(out + "/dataset.json");
            if (m["objects"][0]["views"].get<int>() != views)
                return -2.0;
            return loadJson(out + "/report.json")["peak_rss_mb"].get<double>();
        };
        makeObjects(dir("stream-in"), 1);
        const double small = peak(20), large = peak(2000);
        QVERIFY(small > 0 && large > 0);
        QVERIFY2(large < small + 100, qPrintable(QString("%1 MB vs %2 MB").arg(large).arg(small)));
    }
};

QTEST_GUILESS_MAIN(TestExportSafety)
#include "test_export_safety.moc"
