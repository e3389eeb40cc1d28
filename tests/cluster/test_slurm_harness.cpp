// The Slurm path for real, on this machine: the one-node cluster of tests/cluster/slurm_local.sh
// runs an sbatch array; packaging/slurm/submit.sh submits the shard array and the dependent merge
// with a stand-in graspforge that records its arguments; a failing shard keeps the merge from
// running; a timeout stops the command, its jobs and the daemons. After every run the daemons the
// harness started are gone. The scripts' argument checks and exit-code mapping run without a
// cluster.
#include "cluster/SlurmHarness.h"

#include <QtTest>

using gf::test::readTextFile;
using gf::test::runInLocalSlurm;

namespace {

const QString kSlurmDir = QStringLiteral(GF_SOURCE_DIR "/packaging/slurm");

void writeFile(const QString& path, const QString& text, bool executable = false) {
    QFile f(path);
    QVERIFY2(f.open(QIODevice::WriteOnly | QIODevice::Truncate), qPrintable(path));
    f.write(text.toUtf8());
    f.close();
    if (executable)
        f.setPermissions(f.permissions() | QFileDevice::ExeOwner | QFileDevice::ExeGroup |
                         QFileDevice::ExeOther);
}

QStringList lines(const QString& path) {
    return readTextFile(path).split('\n', Qt::SkipEmptyParts);
}

/// A stand-in for graspforge. As a shard (`--headless ... --output DIR --shard K/N`) it records
/// its arguments in $FAKE_RECORD/shard-K.args and appends "restart=R ARGS..." to shard-K.runs;
/// when $FAKE_RECORD/hold-K exists it blocks on its first run (writing held-K), so that the test
/// can requeue it; it waits $FAKE_SLEEP seconds (so that a merge started too early would see an
/// unfinished shard), writes DIR/done, records when it ended and exits with the status in
/// $FAKE_RECORD/exit-K (default 0). As `merge OUT SHARD...` it records its arguments, when it
/// started and which shards were done at that moment, and writes OUT/dataset.json.
const char* kFakeGraspforge = R"SH(#!/usr/bin/env bash
set -eu
rec=${FAKE_RECORD:?}
now() { date +%s%N; }
if [ "${1:-}" = merge ]; then
    {
        echo "start $(now)"
        for d in "${@:3}"; do
            if [ -f "$d/done" ]; then echo "done $d"; else echo "unfinished $d"; fi
        done
    } >"$rec/merge.state"
    printf '%s\n' "$@" >"$rec/merge.args"
    mkdir -p "$2"
    echo '{"merged": true}' >"$2/dataset.json"
    exit 0
fi
args=("$@")
out=""
shard=""
for ((i = 0; i + 1 < ${#args[@]}; i++)); do
    case ${args[i]} in
    --output) out=${args[i + 1]} ;;
    --shard) shard=${args[i + 1]} ;;
    esac
done
k=${shard%/*}
printf '%s\n' "$@" >"$rec/shard-$k.args"
echo "restart=${SLURM_RESTART_COUNT:-0} $*" >>"$rec/shard-$k.runs"
mkdir -p "$out"
if [ -f "$rec/hold-$k" ] && [ "${SLURM_RESTART_COUNT:-0}" = 0 ]; then
    touch "$rec/held-$k"
    sleep 120
fi
sleep "${FAKE_SLEEP:-0}"
echo "$shard" >"$out/done"
echo "$(now)" >"$rec/shard-$k.end"
exit "$(cat "$rec/exit-$k" 2>/dev/null || echo 0)"
)SH";

struct Script {
    int code = -1;
    QString out, err;
};

Script runScript(const QString& script, const QStringList& args,
                 const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment()) {
    QProcess p;
    p.setProcessEnvironment(env);
    p.start(QStringLiteral("bash"), QStringList{script} + args);
    Script s;
    if (!p.waitForFinished(60000)) {
        p.kill();
        p.waitForFinished();
        s.err = QStringLiteral("[test] script did not finish in 60 s");
        return s;
    }
    s.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    s.out = QString::fromUtf8(p.readAllStandardOutput());
    s.err = QString::fromUtf8(p.readAllStandardError());
    return s;
}

} // namespace

class TestSlurmHarness : public QObject {
    Q_OBJECT

    QTemporaryDir work_;
    QString fake_, config_, meshes_;

private slots:
    void initTestCase() {
        QVERIFY(work_.isValid());
        fake_ = work_.filePath("fake-graspforge");
        writeFile(fake_, kFakeGraspforge, true);
        config_ = work_.filePath("job.json");
        writeFile(config_, "{\"sampling\": {\"count\": 300}}\n");
        meshes_ = work_.filePath("meshes");
        QVERIFY(QDir().mkpath(meshes_));
        writeFile(meshes_ + "/a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    }

    void harnessRefusesBadUsageAndStartsNothing() {
        struct Case {
            QStringList args;
            QString message;
        };
        const QList<Case> cases = {
            {{}, "missing subcommand"},
            {{"start"}, "unknown subcommand \"start\""},
            {{"run"}, "missing COMMAND after --"},
            {{"run", "--"}, "missing COMMAND after --"},
            {{"run", "true"}, "unknown option \"true\" (the command goes after --)"},
            {{"run", "--cpus", "0", "--", "true"}, "--cpus expects a positive integer"},
            {{"run", "--timeout", "soon", "--", "true"}, "--timeout expects a positive number"},
            {{"run", "--cpus"}, "--cpus expects a value"},
        };
        for (const Case& c : cases) {
            const Script s = runScript(gf::test::slurmHarnessScript(), c.args);
            QVERIFY2(s.code == 2, qPrintable(c.args.join(' ') + ": " + s.err));
            QVERIFY2(s.err.contains(c.message), qPrintable(c.args.join(' ') + ": " + s.err));
            QVERIFY2(!s.err.contains("cluster up"), qPrintable(s.err));
        }
    }

    void arrayJobRunsEveryTask() {
        const QString dir = work_.filePath("array");
        QVERIFY(QDir().mkpath(dir));
        writeFile(dir + "/task.sh",
                  "#!/bin/bash\n"
                  "echo \"$SLURM_ARRAY_JOB_ID $SLURM_ARRAY_TASK_ID $SLURM_ARRAY_TASK_COUNT\" "
                  ">\"$GF_TEST_DIR/task-$SLURM_ARRAY_TASK_ID.txt\"\n",
                  true);
        writeFile(dir + "/driver.sh",
                  "set -u\n"
                  "sinfo -h -o '%n %c %t' >\"$GF_TEST_DIR/sinfo\"\n"
                  "id=$(sbatch --parsable --array=0-2 --output=\"$GF_TEST_DIR/slurm-%a.out\" "
                  "\"$GF_TEST_DIR/task.sh\") || exit 10\n"
                  "echo \"$id\" >\"$GF_TEST_DIR/id\"\n"
                  "\"$GF_SLURM_DIR/wait.sh\" --timeout 90 \"$id\" >\"$GF_TEST_DIR/wait.out\"\n");
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("GF_TEST_DIR", dir);
        env.insert("GF_SLURM_DIR", kSlurmDir);
        const auto run = runInLocalSlurm({"bash", dir + "/driver.sh"}, env);
        QVERIFY2(run.exitCode == 0, qPrintable(run.describe()));
        QVERIFY2(run.cleanedUp(), qPrintable(run.describe()));
        QCOMPARE(QSet<QString>(run.daemons.keyBegin(), run.daemons.keyEnd()),
                 (QSet<QString>{"munged", "slurmctld", "slurmd"}));

        // The node: this host with the 2 CPUs of the harness's default, idle before the job.
        const QStringList node = readTextFile(dir + "/sinfo").split(' ', Qt::SkipEmptyParts);
        QCOMPARE(node.size(), 3);
        QCOMPARE(node[1], QString("2"));
        QCOMPARE(node[2].trimmed(), QString("idle"));

        const QString id = readTextFile(dir + "/id").trimmed();
        QVERIFY2(!id.isEmpty(), qPrintable(run.describe()));
        for (int k = 0; k < 3; ++k) {
            const QString got = readTextFile(dir + QString("/task-%1.txt").arg(k)).trimmed();
            QVERIFY2(
                got == QString("%1 %2 3").arg(id).arg(k),
                qPrintable(QString("task %1 wrote \"%2\"\n").arg(k).arg(got) + run.describe()));
        }
        QVERIFY(!QFileInfo::exists(dir + "/task-3.txt"));
        // wait.sh: one line per task, "JOBID_K STATE REASON".
        QStringList states = lines(dir + "/wait.out");
        states.sort();
        QCOMPARE(states.size(), 3);
        for (int k = 0; k < 3; ++k)
            QVERIFY2(states[k].startsWith(QString("%1_%2 COMPLETED ").arg(id).arg(k)),
                     qPrintable(states.join('\n')));
    }

    void submitRunsShardsThenMergeAlsoAfterARequeueButNotAfterAFailure() {
        const QString dir = work_.filePath("submit");
        QVERIFY(QDir().mkpath(dir + "/rec-ok"));
        QVERIFY(QDir().mkpath(dir + "/rec-bad"));
        QVERIFY(QDir().mkpath(dir + "/rec-rq"));
        writeFile(dir + "/rec-rq/hold-0", "");
        // A shard whose objects partly failed (graspforge status 1) is complete: the merge runs.
        writeFile(dir + "/rec-ok/exit-2", "1\n");
        // A shard that could not run (status 2) keeps the merge from running.
        writeFile(dir + "/rec-bad/exit-1", "2\n");
        writeFile(dir + "/driver.sh",
                  "set -u\n"
                  "S=$GF_SLURM_DIR; D=$GF_TEST_DIR\n"
                  // The failing submission runs alongside the good one.
                  "(FAKE_RECORD=$D/rec-bad \"$S/submit.sh\" --config \"$GF_CONFIG\" --input "
                  "\"$GF_MESHES\" --output \"$D/bad\" --shards 3 --cpus 1 --wait --timeout 90 "
                  ">\"$D/bad.ids\" 2>\"$D/bad.err\"; echo $? >\"$D/bad.rc\") &\n"
                  // A shard requeued while it runs starts again with --resume; the merge
                  // waits for its second run.
                  "(FAKE_RECORD=$D/rec-rq \"$S/submit.sh\" --config \"$GF_CONFIG\" --input "
                  "\"$GF_MESHES\" --output \"$D/rq\" --shards 3 --cpus 1 >\"$D/rq.ids\" "
                  "2>\"$D/rq.err\"\n"
                  " . \"$D/rq.ids\"\n"
                  " for i in $(seq 300); do [ -f \"$D/rec-rq/held-0\" ] && break; sleep 0.2; "
                  "done\n"
                  " scontrol requeue \"${ARRAY_JOB_ID}_0\" 2>\"$D/rq.requeue.err\"\n"
                  " echo $? >\"$D/rq.requeue.rc\"\n"
                  " \"$S/wait.sh\" --timeout 90 \"$ARRAY_JOB_ID\" \"$MERGE_JOB_ID\" "
                  ">\"$D/rq.wait\"\n"
                  " echo $? >\"$D/rq.wait.rc\") &\n"
                  "FAKE_RECORD=$D/rec-ok \"$S/submit.sh\" --config \"$GF_CONFIG\" --input "
                  "\"$GF_MESHES\" --output \"$D/ok\" --shards 3 --cpus 1 --time 5 "
                  "--partition debug >\"$D/ok.ids\" 2>\"$D/ok.err\"\n"
                  "echo $? >\"$D/ok.rc\"\n"
                  ". \"$D/ok.ids\"\n"
                  "scontrol show job \"$ARRAY_JOB_ID\" >\"$D/ok.array.job\"\n"
                  "scontrol show job \"$MERGE_JOB_ID\" >\"$D/ok.merge.job\"\n"
                  "\"$S/wait.sh\" --timeout 90 \"$ARRAY_JOB_ID\" \"$MERGE_JOB_ID\" "
                  ">\"$D/ok.wait\"\n"
                  "echo $? >\"$D/ok.wait.rc\"\n"
                  "wait\n");
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("GF_TEST_DIR", dir);
        env.insert("GF_SLURM_DIR", kSlurmDir);
        env.insert("GF_CONFIG", config_);
        env.insert("GF_MESHES", meshes_);
        env.insert("GRASPFORGE", fake_);
        env.insert("FAKE_SLEEP", "1");
        const auto run = runInLocalSlurm({"bash", dir + "/driver.sh"}, env);
        QVERIFY2(run.exitCode == 0, qPrintable(run.describe()));
        QVERIFY2(run.cleanedUp(), qPrintable(run.describe()));
        const QString context = "\n--- submit (ok) stderr:\n" + readTextFile(dir + "/ok.err") +
                                "\n--- submit (bad) stderr:\n" + readTextFile(dir + "/bad.err") +
                                "\n" + run.describe();

        // Submission: both ids printed, the array as requeueable tasks with the options given,
        // the merge held on afterok of the whole array.
        QCOMPARE(readTextFile(dir + "/ok.rc").trimmed(), QString("0"));
        const QStringList ids = lines(dir + "/ok.ids");
        QCOMPARE(ids.size(), 2);
        QVERIFY2(ids[0].startsWith("ARRAY_JOB_ID="), qPrintable(context));
        QVERIFY2(ids[1].startsWith("MERGE_JOB_ID="), qPrintable(context));
        const QString arrayId = ids[0].section('=', 1);
        const QString mergeId = ids[1].section('=', 1);
        QVERIFY(arrayId != mergeId);
        const QString arrayJob = readTextFile(dir + "/ok.array.job");
        const QString mergeJob = readTextFile(dir + "/ok.merge.job");
        for (const char* want : {"JobName=graspforge-shard", "Requeue=1", "TimeLimit=00:05:00",
                                 "Partition=debug", "ArrayTaskId="})
            QVERIFY2(arrayJob.contains(want), qPrintable(QString(want) + "\n" + arrayJob));
        for (const char* want :
             {"JobName=graspforge-merge", "Requeue=0", "TimeLimit=00:05:00", "Partition=debug"})
            QVERIFY2(mergeJob.contains(want), qPrintable(QString(want) + "\n" + mergeJob));
        QVERIFY2(mergeJob.contains("Dependency=afterok:" + arrayId + "_*"), qPrintable(mergeJob));

        // Every shard ran with exactly the documented command line.
        qint64 lastShardEnd = 0;
        for (int k = 0; k < 3; ++k) {
            const QStringList want = {"--headless",
                                      "--config",
                                      config_,
                                      "--input",
                                      meshes_,
                                      "--output",
                                      dir + QString("/ok/shards/%1").arg(k),
                                      "--shard",
                                      QString("%1/3").arg(k),
                                      "--resume",
                                      "--jobs",
                                      "1"};
            QCOMPARE(lines(dir + QString("/rec-ok/shard-%1.args").arg(k)), want);
            lastShardEnd = std::max(
                lastShardEnd,
                readTextFile(dir + QString("/rec-ok/shard-%1.end").arg(k)).trimmed().toLongLong());
            const QString log = readTextFile(dir + QString("/ok/logs/shard-%1.log").arg(k));
            QVERIFY2(log.contains(QString("=== graspforge shard %1/3").arg(k)), qPrintable(log));
        }
        QVERIFY(lastShardEnd > 0);
        QVERIFY2(readTextFile(dir + "/ok/logs/shard-2.log").contains("some objects failed"),
                 qPrintable(context));

        // The merge: after the last shard had finished, over the three shards in order.
        QCOMPARE(lines(dir + "/rec-ok/merge.args"),
                 (QStringList{"merge", dir + "/ok/dataset", dir + "/ok/shards/0",
                              dir + "/ok/shards/1", dir + "/ok/shards/2"}));
        const QStringList state = lines(dir + "/rec-ok/merge.state");
        QCOMPARE(state.size(), 4);
        QVERIFY(state[0].startsWith("start "));
        QVERIFY2(state[0].section(' ', 1).toLongLong() >= lastShardEnd, qPrintable(context));
        for (int k = 0; k < 3; ++k)
            QCOMPARE(state[k + 1], QString("done %1/ok/shards/%2").arg(dir).arg(k));
        QVERIFY(QFileInfo::exists(dir + "/ok/dataset/dataset.json"));
        QCOMPARE(readTextFile(dir + "/ok.wait.rc").trimmed(), QString("0"));
        QStringList states = lines(dir + "/ok.wait");
        states.sort();
        QCOMPARE(states.size(), 4);
        QVERIFY2(states[0].startsWith(arrayId + "_0 COMPLETED"), qPrintable(states.join('\n')));
        QVERIFY2(states[3].startsWith(mergeId + " COMPLETED"), qPrintable(states.join('\n')));

        // The failed shard: --wait says which shard and where its log is, the merge never ran.
        QCOMPARE(readTextFile(dir + "/bad.rc").trimmed(), QString("1"));
        const QString badErr = readTextFile(dir + "/bad.err");
        QVERIFY2(badErr.contains("shard 1: FAILED, see " + dir + "/bad/logs/shard-1.log"),
                 qPrintable(context));
        QVERIFY2(badErr.contains("merge: not run because a shard failed"), qPrintable(context));
        QVERIFY2(!QFileInfo::exists(dir + "/rec-bad/merge.args"), qPrintable(context));
        QVERIFY(QFileInfo::exists(dir + "/rec-bad/shard-0.args"));
        QVERIFY(QFileInfo::exists(dir + "/rec-bad/shard-2.args"));
        QVERIFY2(
            readTextFile(dir + "/bad/logs/shard-1.log").contains("graspforge exited with status 2"),
            qPrintable(context));

        // The requeued shard: two runs with the same command line (--resume included), one log
        // appended to, the merge after the second run.
        QVERIFY2(readTextFile(dir + "/rq.requeue.rc").trimmed() == "0",
                 qPrintable(readTextFile(dir + "/rq.requeue.err") + context));
        QVERIFY2(readTextFile(dir + "/rq.wait.rc").trimmed() == "0",
                 qPrintable(readTextFile(dir + "/rq.wait") + context));
        const QStringList runs = lines(dir + "/rec-rq/shard-0.runs");
        QVERIFY2(runs.size() == 2, qPrintable(runs.join('\n')));
        QVERIFY(runs[0].startsWith("restart=0 --headless "));
        QVERIFY(runs[1].startsWith("restart=1 --headless "));
        QCOMPARE(runs[0].section(' ', 1), runs[1].section(' ', 1));
        QVERIFY(runs[0].contains(" --shard 0/3 --resume --jobs 1"));
        QCOMPARE(lines(dir + "/rec-rq/shard-1.runs").size(), 1);
        const QString rqLog = readTextFile(dir + "/rq/logs/shard-0.log");
        QVERIFY2(rqLog.contains("restart 0,") && rqLog.contains("restart 1,"), qPrintable(rqLog));
        const qint64 rqEnd = readTextFile(dir + "/rec-rq/shard-0.end").trimmed().toLongLong();
        const QStringList rqMerge = lines(dir + "/rec-rq/merge.state");
        QCOMPARE(rqMerge.size(), 4);
        QVERIFY(rqEnd > 0 && rqMerge[0].section(' ', 1).toLongLong() >= rqEnd);
        QCOMPARE(rqMerge[1], "done " + dir + "/rq/shards/0");
    }

    void timeoutStopsTheCommandItsJobsAndTheDaemons() {
        const QString dir = work_.filePath("timeout");
        QVERIFY(QDir().mkpath(dir));
        writeFile(dir + "/job.sh", "#!/bin/bash\necho $$ >\"$GF_TEST_DIR/job.pid\"\nsleep 300\n",
                  true);
        writeFile(dir + "/driver.sh",
                  "echo $$ >\"$GF_TEST_DIR/driver.pid\"\n"
                  "id=$(sbatch --parsable --output=/dev/null \"$GF_TEST_DIR/job.sh\") || exit 10\n"
                  "for i in $(seq 150); do [ -s \"$GF_TEST_DIR/job.pid\" ] && break; sleep 0.2; "
                  "done\n"
                  "\"$GF_SLURM_DIR/wait.sh\" --timeout 1 \"$id\" >\"$GF_TEST_DIR/wait.out\"\n"
                  "echo $? >\"$GF_TEST_DIR/wait.rc\"\n"
                  "sleep 300\n");
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("GF_TEST_DIR", dir);
        env.insert("GF_SLURM_DIR", kSlurmDir);
        const auto run = runInLocalSlurm({"bash", dir + "/driver.sh"}, env, 8);
        QVERIFY2(run.exitCode == 124, qPrintable(run.describe()));
        QVERIFY2(run.err.contains("command still running after 8 s"), qPrintable(run.err));
        // A failed run prints the daemon logs.
        QVERIFY2(run.err.contains("----- slurm_local: slurmctld.log"), qPrintable(run.err));
        QVERIFY2(run.cleanedUp(), qPrintable(run.describe()));

        QCOMPARE(readTextFile(dir + "/wait.rc").trimmed(), QString("124"));
        QVERIFY2(lines(dir + "/wait.out").value(0).contains(" RUNNING"),
                 qPrintable(readTextFile(dir + "/wait.out")));
        const qint64 jobPid = readTextFile(dir + "/job.pid").trimmed().toLongLong();
        const qint64 driverPid = readTextFile(dir + "/driver.pid").trimmed().toLongLong();
        QVERIFY2(jobPid > 0 && driverPid > 0, qPrintable(run.describe()));
        QVERIFY2(!gf::test::processExists(jobPid), "the job still runs after the harness exited");
        QVERIFY2(!gf::test::processExists(driverPid), "the command outlived the harness");
    }

    void terminatingTheHarnessStopsEverything() {
        // What a test runner's TERM does: the harness stops the command and its daemons.
        QTemporaryDir tmp;
        QVERIFY(tmp.isValid());
        const QString pids = tmp.filePath("pids");
        QProcess p;
        const QString cmdPid = tmp.filePath("cmd.pid");
        p.start("bash", {gf::test::slurmHarnessScript(), "run", "--pids-file", pids, "--", "bash",
                         "-c", "echo $$ >\"$0\"; exec sleep 300", cmdPid});
        QVERIFY(p.waitForStarted());
        QString err;
        QDeadlineTimer deadline(120000);
        while (!QFileInfo::exists(pids) && !deadline.hasExpired() && p.state() == QProcess::Running)
            p.waitForFinished(200);
        err += QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(QFileInfo::exists(pids), qPrintable(err));
        p.terminate();
        QVERIFY(p.waitForFinished(120000));
        err += QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(p.exitStatus() == QProcess::NormalExit && p.exitCode() == 143, qPrintable(err));
        QVERIFY2(err.contains("interrupted by SIGTERM"), qPrintable(err));
        const QStringList daemons = lines(pids);
        QCOMPARE(daemons.size(), 3);
        for (const QString& d : daemons)
            QVERIFY2(!gf::test::processExists(d.section(' ', 1).toLongLong()), qPrintable(d));
        const auto scratch =
            QRegularExpression("SLURM_CONF=(\\S+)/etc/slurm\\.conf").match(err).captured(1);
        QVERIFY2(!scratch.isEmpty() && !QFileInfo::exists(scratch), qPrintable(err));
        QVERIFY(!gf::test::anyProcessMentions(scratch));
        const qint64 command = readTextFile(cmdPid).trimmed().toLongLong();
        QVERIFY(command > 0);
        QVERIFY2(!gf::test::processExists(command), "the command outlived the harness");
    }

    void submitRefusesBadArgumentsAndShowsWhatItWouldRun() {
        const QString submit = kSlurmDir + "/submit.sh";
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("GRASPFORGE", fake_);
        const QString out = work_.filePath("dry");
        const QStringList base = {"--config", config_, "--input", meshes_, "--output", out};
        struct Case {
            QStringList args;
            QString message;
            QString graspforge = {};
        };
        const QList<Case> cases = {
            {{}, "missing --config FILE"},
            {{"--config", config_, "--output", out, "--shards", "3"}, "missing --input PATH"},
            {base, "missing --shards N"},
            {base + QStringList{"--shards", "0"}, "--shards expects a positive integer, got \"0\""},
            {base + QStringList{"--shards", "two"}, "--shards expects a positive integer"},
            {base + QStringList{"--shards", "3", "--cpus", "-1"}, "--cpus expects a positive"},
            {base + QStringList{"--shards"}, "--shards expects a value"},
            {base + QStringList{"--shards", "3", "--colour"}, "unknown argument \"--colour\""},
            {{"--config", work_.filePath("none.json"), "--input", meshes_, "--output", out,
              "--shards", "3"},
             "--config " + work_.filePath("none.json") + ": no such readable file"},
            {{"--config", config_, "--input", work_.filePath("nowhere"), "--output", out,
              "--shards", "3"},
             "--input " + work_.filePath("nowhere") + ": no such file or folder"},
            {base + QStringList{"--shards", "3", "--only", "3"},
             "--only: shard 3 does not exist with --shards 3 (0..2)"},
            {base + QStringList{"--shards", "3", "--only", "2-1"},
             "--only: range 2-1 runs backwards"},
            {base + QStringList{"--shards", "3", "--only", "all"}, "--only expects shard numbers"},
            {base + QStringList{"--shards", "3"}, "GRASPFORGE=/nonexistent/graspforge is not an",
             "/nonexistent/graspforge"},
            {base + QStringList{"--shards", "3"},
             "no-such-graspforge not found on PATH; set "
             "GRASPFORGE=/path/to/graspforge",
             "no-such-graspforge"},
        };
        for (const Case& c : cases) {
            QProcessEnvironment e = env;
            if (!c.graspforge.isEmpty())
                e.insert("GRASPFORGE", c.graspforge);
            const Script s = runScript(submit, c.args, e);
            QVERIFY2(s.code == 2, qPrintable(c.args.join(' ') + ": " + s.err));
            QVERIFY2(s.err.contains(c.message), qPrintable(c.args.join(' ') + ": " + s.err));
        }
        QVERIFY2(!QFileInfo::exists(out), "a refused submission created its output folder");

        // Leftovers of a run with more shards: shard membership depends on N, so refuse.
        QVERIFY(QDir().mkpath(out + "/shards/5"));
        Script s = runScript(submit, base + QStringList{"--shards", "3", "--dry-run"}, env);
        QCOMPARE(s.code, 2);
        QVERIFY2(s.err.contains(out + "/shards/5 exists but --shards is 3"), qPrintable(s.err));
        QVERIFY(QDir(out + "/shards/5").removeRecursively());

        s = runScript(submit,
                      base + QStringList{"--shards", "4", "--cpus=8", "--partition", "gpu",
                                         "--time", "02:00:00", "--merge-time", "10", "--only",
                                         "1,3", "--sbatch-arg=--account=proj", "--dry-run"},
                      env);
        QVERIFY2(s.code == 0, qPrintable(s.err));
        const QStringList cmds = s.out.split('\n', Qt::SkipEmptyParts);
        QCOMPARE(cmds.size(), 3);
        QCOMPARE(cmds[0], "GRASPFORGE=" + fake_);
        const QString shardCmd = "sbatch --parsable --export=ALL --job-name=graspforge-shard "
                                 "--array=1\\,3 --cpus-per-task=8 --output=" +
                                 out +
                                 "/logs/shard-%a.log --time=02:00:00 --partition=gpu "
                                 "--account=proj " +
                                 kSlurmDir + "/shard.sbatch " + config_ + " " + out + " 4 " +
                                 meshes_;
        QCOMPARE(cmds[1].trimmed(), shardCmd);
        const QString mergeCmd = "sbatch --parsable --export=ALL --job-name=graspforge-merge "
                                 "--cpus-per-task=1 --kill-on-invalid-dep=yes --output=" +
                                 out +
                                 "/logs/merge.log --time=10 --partition=gpu "
                                 "--account=proj --dependency=afterok:\\<ARRAY_JOB_ID\\> " +
                                 kSlurmDir + "/merge.sbatch " + out + " 4";
        QCOMPARE(cmds[2].trimmed(), mergeCmd);
        QVERIFY2(!QFileInfo::exists(out + "/logs"), "a dry run created folders");
    }

    void shardScriptPassesTheShardAndMapsExitCodes() {
        const QString script = kSlurmDir + "/shard.sbatch";
        const QString rec = work_.filePath("direct");
        QVERIFY(QDir().mkpath(rec));
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        for (const QString& k : env.keys())
            if (k.startsWith("SLURM_"))
                env.remove(k);
        env.insert("GRASPFORGE", fake_);
        env.insert("FAKE_RECORD", rec);
        const QStringList args = {config_, rec + "/out", "4", meshes_, meshes_ + "/a.obj"};

        Script s = runScript(script, args, env);
        QCOMPARE(s.code, 2);
        QVERIFY2(s.err.contains("SLURM_ARRAY_TASK_ID is not set"), qPrintable(s.err));

        env.insert("SLURM_ARRAY_TASK_ID", "4");
        s = runScript(script, args, env);
        QCOMPARE(s.code, 2);
        QVERIFY2(s.err.contains("array task 4 does not fit 4 shards (use --array=0-3)"),
                 qPrintable(s.err));

        s = runScript(script, {config_, rec + "/out"}, env);
        QCOMPARE(s.code, 2);
        QVERIFY2(s.err.contains("usage:"), qPrintable(s.err));

        // --jobs follows the task's CPUs, else the node's; graspforge's 1 (some objects failed)
        // completes the shard, anything else fails it with graspforge's status.
        struct Case {
            QString cpusPerTask, cpusOnNode;
            int graspforgeExit;
            QString wantJobs;
            int wantExit;
        };
        const QList<Case> cases = {{"6", "8", 0, "6", 0},
                                   {"", "8", 1, "8", 0},
                                   {"", "", 2, "1", 2},
                                   {"3", "", 130, "3", 130}};
        for (const Case& c : cases) {
            QProcessEnvironment e = env;
            e.insert("SLURM_ARRAY_TASK_ID", "3");
            if (!c.cpusPerTask.isEmpty())
                e.insert("SLURM_CPUS_PER_TASK", c.cpusPerTask);
            if (!c.cpusOnNode.isEmpty())
                e.insert("SLURM_CPUS_ON_NODE", c.cpusOnNode);
            writeFile(rec + "/exit-3", QString::number(c.graspforgeExit) + "\n");
            s = runScript(script, args, e);
            QVERIFY2(
                s.code == c.wantExit,
                qPrintable(QString("graspforge exit %1 -> %2: ").arg(c.graspforgeExit).arg(s.code) +
                           s.err));
            QCOMPARE(lines(rec + "/shard-3.args"),
                     (QStringList{"--headless", "--config", config_, "--input", meshes_,
                                  meshes_ + "/a.obj", "--output", rec + "/out/shards/3", "--shard",
                                  "3/4", "--resume", "--jobs", c.wantJobs}));
        }

        // The merge script lists every shard in numeric order, also past 9.
        s = runScript(kSlurmDir + "/merge.sbatch", {rec + "/out", "12"}, env);
        QVERIFY2(s.code == 0, qPrintable(s.err));
        QStringList want = {"merge", rec + "/out/dataset"};
        for (int k = 0; k < 12; ++k)
            want << QString("%1/out/shards/%2").arg(rec).arg(k);
        QCOMPARE(lines(rec + "/merge.args"), want);
        s = runScript(kSlurmDir + "/merge.sbatch", {rec + "/out", "0"}, env);
        QCOMPARE(s.code, 2);
    }

    void waitRefusesBadUsage() {
        const QString wait = kSlurmDir + "/wait.sh";
        for (const QStringList& args :
             QList<QStringList>{{}, {"--timeout"}, {"--timeout", "x", "1"}, {"12a"}, {"-v", "1"}}) {
            const Script s = runScript(wait, args);
            QVERIFY2(s.code == 2, qPrintable(args.join(' ') + ": " + s.err));
            QVERIFY2(s.err.contains("usage:"), qPrintable(s.err));
        }
    }
};

QTEST_GUILESS_MAIN(TestSlurmHarness)
#include "test_slurm_harness.moc"
