// Runs a command inside the throwaway one-node Slurm cluster of tests/cluster/slurm_local.sh
// (munged, slurmctld and slurmd on this machine, all state in a scratch folder) and reports what
// a test needs to check afterwards: the exit status, the output, the PIDs of the daemons the
// harness started, their logs and the scratch folder. Needs root (CI runs tests as root).
//
//     const auto run = gf::test::runInLocalSlurm({"bash", script});
//     QVERIFY2(run.exitCode == 0, qPrintable(run.describe()));
//     QVERIFY2(run.cleanedUp(), qPrintable(run.describe()));
#pragma once

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QMap>
#include <QProcess>
#include <QRegularExpression>
#include <QString>
#include <QStringList>
#include <QTemporaryDir>

namespace gf::test {

inline QString slurmHarnessScript() {
    return QStringLiteral(GF_SOURCE_DIR "/tests/cluster/slurm_local.sh");
}

inline QString readTextFile(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return QString::fromUtf8(f.readAll());
}

inline bool processExists(qint64 pid) {
    return pid > 0 && QFileInfo::exists(QStringLiteral("/proc/%1").arg(pid));
}

/// True when some running process mentions `text` on its command line.
inline bool anyProcessMentions(const QString& text) {
    const QStringList pids = QDir(QStringLiteral("/proc")).entryList(QDir::Dirs);
    for (const QString& pid : pids) {
        bool isPid = false;
        pid.toLongLong(&isPid);
        if (!isPid)
            continue;
        QFile f(QStringLiteral("/proc/%1/cmdline").arg(pid));
        if (f.open(QIODevice::ReadOnly) && QString::fromUtf8(f.readAll()).contains(text))
            return true;
    }
    return false;
}

struct SlurmRun {
    /// The harness's status: the command's own, 124 command timed out, 125 the cluster did not
    /// come up, 2 bad usage; -1 when the harness itself crashed or had to be killed.
    int exitCode = -1;
    QString out, err;
    /// "munged", "slurmctld", "slurmd" -> PID, as the harness wrote them once the cluster was up.
    QMap<QString, qint64> daemons;
    /// The daemons' logs (all of them, concatenated with headers).
    QString logs;
    /// The scratch folder (state, spool, sockets, key), parsed from the harness's output.
    QString scratch;

    /// Every daemon the harness started has exited, its scratch folder is gone and no process
    /// still refers to it.
    bool cleanedUp() const {
        if (daemons.size() != 3)
            return false;
        for (qint64 pid : daemons)
            if (processExists(pid))
                return false;
        return !scratch.isEmpty() && !QFileInfo::exists(scratch) && !anyProcessMentions(scratch);
    }

    /// Everything a failure message needs.
    QString describe() const {
        QString pids;
        for (auto it = daemons.begin(); it != daemons.end(); ++it)
            pids += QStringLiteral("%1=%2%3 ")
                        .arg(it.key())
                        .arg(it.value())
                        .arg(processExists(it.value()) ? " (STILL RUNNING)" : "");
        return QStringLiteral("harness exit %1; daemons: %2\n--- stdout:\n%3\n--- stderr:\n%4\n"
                              "--- daemon logs:\n%5")
            .arg(exitCode)
            .arg(pids, out, err, logs);
    }
};

/// Starts the cluster, runs `command` (program and arguments) in it with SLURM_CONF set, waits
/// for the harness to stop its daemons and returns. The command is stopped after
/// `timeoutSeconds`; the harness gets two more minutes for starting and cleaning up, then a TERM
/// (so that it still stops its daemons), and a KILL only as the very last resort.
inline SlurmRun
runInLocalSlurm(const QStringList& command,
                const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment(),
                int timeoutSeconds = 120, const QString& workDir = {}) {
    SlurmRun run;
    QTemporaryDir tmp;
    if (!tmp.isValid()) {
        run.err = QStringLiteral("cannot create a temporary folder");
        return run;
    }
    const QString pidsFile = tmp.filePath(QStringLiteral("pids"));
    const QString logDir = tmp.filePath(QStringLiteral("logs"));
    QStringList args = {slurmHarnessScript(),          QStringLiteral("run"),
                        QStringLiteral("--pids-file"), pidsFile,
                        QStringLiteral("--log-dir"),   logDir,
                        QStringLiteral("--timeout"),   QString::number(timeoutSeconds),
                        QStringLiteral("--")};
    args += command;

    QProcess p;
    p.setProcessEnvironment(env);
    if (!workDir.isEmpty())
        p.setWorkingDirectory(workDir);
    p.start(QStringLiteral("bash"), args);
    if (!p.waitForStarted()) {
        run.err = QStringLiteral("cannot start bash: ") + p.errorString();
        return run;
    }
    bool killed = false;
    if (!p.waitForFinished((timeoutSeconds + 120) * 1000)) {
        p.terminate();
        if (!p.waitForFinished(60000)) {
            p.kill();
            p.waitForFinished();
        }
        killed = true;
    }
    run.exitCode = (p.exitStatus() == QProcess::NormalExit && !killed) ? p.exitCode() : -1;
    run.out = QString::fromUtf8(p.readAllStandardOutput());
    run.err = QString::fromUtf8(p.readAllStandardError());
    if (killed)
        run.err += QStringLiteral("\n[test] the harness overran its bound and was stopped");

    for (const QString& line : readTextFile(pidsFile).split('\n', Qt::SkipEmptyParts)) {
        const QStringList f = line.split(' ', Qt::SkipEmptyParts);
        if (f.size() == 2)
            run.daemons[f[0]] = f[1].toLongLong();
    }
    const QStringList logs = QDir(logDir).entryList(QDir::Files, QDir::Name);
    for (const QString& name : logs)
        run.logs += QStringLiteral("----- %1\n").arg(name) + readTextFile(logDir + '/' + name);
    const auto m =
        QRegularExpression(QStringLiteral("SLURM_CONF=(\\S+)/etc/slurm\\.conf")).match(run.err);
    if (m.hasMatch())
        run.scratch = m.captured(1);
    return run;
}

} // namespace gf::test
