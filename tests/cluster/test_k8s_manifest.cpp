// The Kubernetes manifests of packaging/k8s/, parsed with Debian's python3-yaml and checked: an
// Indexed Job whose completions are the N of --shard K/N, the index variable, one shared claim
// mounted where the commands read and write, the merge Job over every shard. The container
// commands then run for real (after Kubernetes' $(VAR) expansion, under /bin/sh as in the image)
// with a stand-in graspforge, for every index and for the merge. The image's runtime-package
// list is computed for the real binary.
#include <nlohmann/json.hpp>

#include <QtTest>

using nlohmann::json;

namespace {

const QString kK8sDir = QStringLiteral(GF_SOURCE_DIR "/packaging/k8s");

struct Proc {
    int code = -1;
    QString out, err;
};

Proc runProcess(const QString& program, const QStringList& args,
                const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment()) {
    QProcess p;
    p.setProcessEnvironment(env);
    p.start(program, args);
    Proc r;
    if (!p.waitForFinished(60000)) {
        p.kill();
        p.waitForFinished();
        r.err = QStringLiteral("[test] did not finish in 60 s");
        return r;
    }
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

/// file name -> every YAML document of that file, as JSON, for the manifests of packaging/k8s/
/// (one run of Debian's python3, whose yaml module is python3-yaml).
json loadManifests(const QStringList& names) {
    QStringList paths;
    for (const QString& n : names)
        paths << kK8sDir + "/" + n;
    const Proc r = runProcess(
        QStringLiteral("/usr/bin/python3"),
        QStringList{QStringLiteral("-c"),
                    QStringLiteral("import json, os, sys, yaml\n"
                                   "json.dump({os.path.basename(p): list(yaml.safe_load_all("
                                   "open(p))) for p in sys.argv[1:]}, sys.stdout)\n")} +
            paths);
    if (r.code != 0)
        throw std::runtime_error(r.err.toStdString());
    return json::parse(r.out.toStdString());
}

/// Kubernetes' expansion of a container's command and args: $(NAME) becomes the value of the
/// container variable NAME when there is one and stays as written otherwise; $$ is a literal $.
QString k8sExpand(const QString& s, const QMap<QString, QString>& vars) {
    QString out;
    for (qsizetype i = 0; i < s.size();) {
        if (s[i] == '$' && i + 1 < s.size() && s[i + 1] == '$') {
            out += '$';
            i += 2;
        } else if (s[i] == '$' && i + 1 < s.size() && s[i + 1] == '(') {
            const qsizetype close = s.indexOf(')', i + 2);
            if (close < 0) {
                out += s.mid(i);
                break;
            }
            const QString name = s.mid(i + 2, close - i - 2);
            out += vars.contains(name) ? vars[name] : s.mid(i, close - i + 1);
            i = close + 1;
        } else {
            out += s[i++];
        }
    }
    return out;
}

/// The first document of `docs` whose kind is `kind`.
const json& findKind(const json& docs, const std::string& kind) {
    for (const json& d : docs)
        if (d.is_object() && d.value("kind", "") == kind)
            return d;
    throw std::runtime_error("no " + kind + " document");
}

const json& onlyContainer(const json& podSpec) {
    const json& cs = podSpec.at("containers");
    if (cs.size() != 1)
        throw std::runtime_error("expected one container");
    return cs[0];
}

/// name -> literal value of a container's env entries (valueFrom entries are left out).
QMap<QString, QString> literalEnv(const json& container) {
    QMap<QString, QString> env;
    for (const json& e : container.value("env", json::array()))
        if (e.contains("value"))
            env[QString::fromStdString(e.at("name"))] =
                QString::fromStdString(e.at("value").get<std::string>());
    return env;
}

const json* envEntry(const json& container, const std::string& name) {
    if (!container.contains("env"))
        return nullptr;
    for (const json& e : container.at("env"))
        if (e.value("name", "") == name)
            return &e;
    return nullptr;
}

QString str(const json& j) {
    return QString::fromStdString(j.get<std::string>());
}

void writeExecutable(const QString& path, const QByteArray& text) {
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    f.write(text);
    f.close();
    f.setPermissions(f.permissions() | QFileDevice::ExeOwner);
}

QStringList readLines(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return QString::fromUtf8(f.readAll()).split('\n', Qt::SkipEmptyParts);
}

} // namespace

class TestK8sManifest : public QObject {
    Q_OBJECT

    json pvc_, shards_, merge_, dataPod_;
    QTemporaryDir tmp_;
    QString fakeDir_;

    /// Runs a container's command like the kubelet would, with the shared volume at `data`
    /// instead of its mount path, and a stand-in graspforge first on PATH that records its
    /// arguments in data/args and exits with `fakeExit`.
    Proc runContainer(const json& container, const QMap<QString, QString>& extra,
                      const QString& data, int fakeExit) {
        QMap<QString, QString> vars = literalEnv(container);
        for (auto it = extra.begin(); it != extra.end(); ++it)
            vars[it.key()] = it.value();
        QStringList argv;
        for (const json& a : container.at("command"))
            argv << k8sExpand(str(a), vars);
        for (const json& a : container.value("args", json::array()))
            argv << k8sExpand(str(a), vars);
        QProcessEnvironment env;
        for (auto it = vars.begin(); it != vars.end(); ++it)
            env.insert(it.key(), it.value());
        env.insert("GF_DATA", data);
        env.insert("PATH", fakeDir_ + ":/usr/bin:/bin");
        env.insert("FAKE_ARGS", data + "/args");
        env.insert("FAKE_EXIT", QString::number(fakeExit));
        QFile::remove(data + "/args");
        return runProcess(argv.value(0), argv.mid(1), env);
    }

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        try {
            const json m =
                loadManifests({"pvc.yaml", "shards-job.yaml", "merge-job.yaml", "data-pod.yaml"});
            pvc_ = m.at("pvc.yaml");
            shards_ = m.at("shards-job.yaml");
            merge_ = m.at("merge-job.yaml");
            dataPod_ = m.at("data-pod.yaml");
        } catch (const std::exception& e) {
            QFAIL(e.what());
        }
        fakeDir_ = tmp_.filePath("bin");
        QVERIFY(QDir().mkpath(fakeDir_));
        writeExecutable(fakeDir_ + "/graspforge",
                        "#!/bin/sh\nprintf '%s\\n' \"$@\" >\"$FAKE_ARGS\"\nexit \"$FAKE_EXIT\"\n");
    }

    void shardJobIsAnIndexedJob() {
        QCOMPARE(shards_.size(), std::size_t(1));
        const json& job = findKind(shards_, "Job");
        QCOMPARE(job.at("apiVersion").get<std::string>(), std::string("batch/v1"));
        const json& spec = job.at("spec");
        QCOMPARE(spec.at("completionMode").get<std::string>(), std::string("Indexed"));
        const int n = spec.at("completions").get<int>();
        QVERIFY(n >= 1);
        const int parallelism = spec.at("parallelism").get<int>();
        QVERIFY(parallelism >= 1 && parallelism <= n);
        QVERIFY(spec.at("backoffLimit").get<int>() >= 1);
        const json& pod = spec.at("template").at("spec");
        // podFailurePolicy requires Never; a retried pod then gets the same index.
        QCOMPARE(pod.at("restartPolicy").get<std::string>(), std::string("Never"));
        const json& container = onlyContainer(pod);
        const json& rule = spec.at("podFailurePolicy").at("rules").at(0);
        QCOMPARE(rule.at("action").get<std::string>(), std::string("FailJob"));
        QCOMPARE(rule.at("onExitCodes").at("containerName"), container.at("name"));
        QCOMPARE(rule.at("onExitCodes").at("values"), json::array({2}));
        QVERIFY(container.at("resources").at("requests").contains("cpu"));
        QVERIFY(container.at("resources").at("limits").contains("memory"));
    }

    void commandUsesTheIndexAndTheShardCount() {
        const json& spec = findKind(shards_, "Job").at("spec");
        const json& container = onlyContainer(spec.at("template").at("spec"));
        QCOMPARE(container.at("command"), json::array({"/bin/sh", "-c"}));
        const QString script = str(container.at("args").at(0));
        QVERIFY2(script.contains("--shard \"$JOB_COMPLETION_INDEX/$GF_SHARDS\""),
                 qPrintable(script));
        QVERIFY2(script.contains("--resume"), qPrintable(script));
        // N of --shard K/N is the Job's completion count, in both Jobs.
        const QString n = QString::number(spec.at("completions").get<int>());
        QCOMPARE(literalEnv(container).value("GF_SHARDS"), n);
        const json& mergeContainer =
            onlyContainer(findKind(merge_, "Job").at("spec").at("template").at("spec"));
        QCOMPARE(literalEnv(mergeContainer).value("GF_SHARDS"), n);
        // --jobs follows the container's CPU limit.
        const json* jobs = envEntry(container, "GF_JOBS");
        QVERIFY(jobs);
        const json& ref = jobs->at("valueFrom").at("resourceFieldRef");
        QCOMPARE(ref.at("resource").get<std::string>(), std::string("limits.cpu"));
        QCOMPARE(ref.at("containerName"), container.at("name"));
        QVERIFY(container.at("resources").at("limits").contains("cpu"));
    }

    void everyPodMountsTheSharedClaimWhereItsCommandWorks() {
        const json& claim = findKind(pvc_, "PersistentVolumeClaim");
        const std::string claimName = claim.at("metadata").at("name");
        const auto modes = claim.at("spec").at("accessModes");
        QVERIFY2(std::find(modes.begin(), modes.end(), "ReadWriteMany") != modes.end(),
                 "shard pods on several nodes share the claim");
        const std::vector<const json*> pods = {
            &findKind(shards_, "Job").at("spec").at("template").at("spec"),
            &findKind(merge_, "Job").at("spec").at("template").at("spec"),
            &findKind(dataPod_, "Pod").at("spec")};
        for (const json* pod : pods) {
            std::string volume;
            for (const json& v : pod->at("volumes"))
                if (v.contains("persistentVolumeClaim") &&
                    v.at("persistentVolumeClaim").at("claimName") == claimName)
                    volume = v.at("name");
            QVERIFY2(!volume.empty(), "a pod does not use the shared claim");
            const json& container = onlyContainer(*pod);
            std::string mountPath;
            for (const json& m : container.at("volumeMounts"))
                if (m.at("name") == volume)
                    mountPath = m.at("mountPath");
            QCOMPARE(QString::fromStdString(mountPath), QString("/data"));
            // The commands locate everything through GF_DATA: it must be the mount path.
            if (container.contains("args"))
                QCOMPARE(literalEnv(container).value("GF_DATA"), QString("/data"));
        }
    }

    void shardCommandRunsForEveryIndex() {
        const json& spec = findKind(shards_, "Job").at("spec");
        const json& container = onlyContainer(spec.at("template").at("spec"));
        const int n = spec.at("completions").get<int>();
        const QString data = tmp_.filePath("data");
        QVERIFY(QDir().mkpath(data));
        // The kubelet rounds limits.cpu up to whole CPUs with divisor 1.
        const QString cpus = str(container.at("resources").at("limits").at("cpu"));
        for (int k = 0; k < n; ++k) {
            const Proc r = runContainer(
                container, {{"JOB_COMPLETION_INDEX", QString::number(k)}, {"GF_JOBS", cpus}}, data,
                0);
            QVERIFY2(r.code == 0, qPrintable(r.err));
            const QStringList args = readLines(data + "/args");
            QCOMPARE(args,
                     (QStringList{"--headless", "--config", data + "/job.json", "--input",
                                  data + "/meshes", "--output",
                                  data + QString("/out/shards/%1").arg(k), "--shard",
                                  QString("%1/%2").arg(k).arg(n), "--resume", "--jobs", cpus}));
        }
        // Status 1 (some objects failed) completes the shard; others fail the pod with theirs.
        for (const auto& [graspforgeExit, podExit] :
             std::vector<std::pair<int, int>>{{1, 0}, {2, 2}, {130, 130}}) {
            const Proc r = runContainer(
                container, {{"JOB_COMPLETION_INDEX", "1"}, {"GF_JOBS", "2"}}, data, graspforgeExit);
            QVERIFY2(r.code == podExit, qPrintable(QString("graspforge %1 -> pod %2: %3")
                                                       .arg(graspforgeExit)
                                                       .arg(r.code)
                                                       .arg(r.err)));
            QVERIFY(readLines(data + "/args").contains("1/" + QString::number(n)));
        }
    }

    void mergeJobCombinesEveryShard() {
        const json& job = findKind(merge_, "Job");
        QVERIFY(!job.at("spec").contains("completionMode") ||
                job.at("spec").at("completionMode") == "NonIndexed");
        QVERIFY(job.at("metadata").at("name") !=
                findKind(shards_, "Job").at("metadata").at("name"));
        const json& container = onlyContainer(job.at("spec").at("template").at("spec"));
        const QString data = tmp_.filePath("merge");
        QVERIFY(QDir().mkpath(data));
        const int n = literalEnv(container).value("GF_SHARDS").toInt();
        for (int shards : {n, 12}) {
            const Proc r =
                runContainer(container, {{"GF_SHARDS", QString::number(shards)}}, data, 0);
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QStringList want = {"merge", data + "/out/dataset"};
            for (int k = 0; k < shards; ++k)
                want << data + QString("/out/shards/%1").arg(k);
            QCOMPARE(readLines(data + "/args"), want);
        }
        const Proc r = runContainer(container, {}, data, 3);
        QCOMPARE(r.code, 3);
    }

    void imageGetsThePackagesOfTheBinarysLibraries() {
        const Proc r = runProcess(kK8sDir + "/runtime-packages.sh", {GF_APP_PATH});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const QStringList packages = r.out.split('\n', Qt::SkipEmptyParts);
        QVERIFY2(packages.contains("libc6"), qPrintable(r.out));
        QVERIFY2(packages.contains("libassimp5"), qPrintable(r.out));
        // Every one is a Debian package (installed here, since the binary runs here).
        const Proc q =
            runProcess("dpkg-query", QStringList{"-W", "-f=${Package} ${Status}\\n"} + packages);
        QVERIFY2(q.code == 0, qPrintable(q.err));
        QStringList installed = q.out.split('\n', Qt::SkipEmptyParts);
        QCOMPARE(installed.size(), packages.size());
        for (const QString& line : installed)
            QVERIFY2(line.endsWith(" install ok installed"), qPrintable(line));
        QCOMPARE(runProcess(kK8sDir + "/runtime-packages.sh", {}).code, 2);
        QCOMPARE(runProcess(kK8sDir + "/runtime-packages.sh", {tmp_.filePath("none")}).code, 2);
    }
};

QTEST_GUILESS_MAIN(TestK8sManifest)
#include "test_k8s_manifest.moc"
