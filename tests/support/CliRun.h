// Running the graspforge binary from a test, and writing small inputs.
#pragma once

#include "core/mesh/Mesh.h"

#include <nlohmann/json.hpp>

#include <QDir>
#include <QDirIterator>
#include <QProcess>
#include <QString>
#include <QStringList>

#include <fstream>
#include <sstream>
#include <string>

namespace gftest {

struct Run {
    int code = -1;
    QString out, err;
};

inline QProcessEnvironment headlessEnv() {
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove("DISPLAY");
    env.remove("WAYLAND_DISPLAY");
    env.remove("QT_QPA_PLATFORM");
    return env;
}

/// Run `program` (the graspforge binary by default) to its end.
inline Run runProgram(const QString& program, const QStringList& args,
                      const QString& workDir = QString(), int timeoutMs = 300000) {
    QProcess p;
    p.setProcessEnvironment(headlessEnv());
    if (!workDir.isEmpty())
        p.setWorkingDirectory(workDir);
    p.start(program, args);
    if (!p.waitForFinished(timeoutMs)) {
        p.kill();
        p.waitForFinished();
    }
    Run r;
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

inline Run runApp(const QStringList& args) {
    return runProgram(GF_APP_PATH, args);
}

inline void writeText(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

inline void writeObj(const std::string& path, const gf::TriMesh& m, double scale = 1.0) {
    std::ostringstream s;
    for (const auto& v : m.vertices)
        s << "v " << v.x() * scale << " " << v.y() * scale << " " << v.z() * scale << "\n";
    for (const auto& f : m.faces)
        s << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
    writeText(path, s.str());
}

/// A job file in `dir` (small and fast by default), with `extra` merged over it.
inline QString writeConfig(const QString& dir,
                           const nlohmann::json& extra = nlohmann::json::object(),
                           const QString& name = "job.json") {
    nlohmann::json j = {{"sampling", {{"count", 200}}},
                        {"selection", {{"max_candidates", 100}}},
                        {"render", {{"views", 2}}},
                        {"camera", {{"width", 160}, {"height", 120}, {"fx", 150}, {"fy", 150}}}};
    if (extra.is_object()) // a bare {} arrives as null
        j.merge_patch(extra);
    const QString path = dir + "/" + name;
    writeText(path.toStdString(), j.dump(2));
    return path;
}

/// Relative paths of the dataset's files (no lock, no timing report), sorted.
inline QStringList datasetFiles(const QString& dir) {
    QStringList out;
    QDirIterator it(dir, QDir::Files | QDir::Hidden, QDirIterator::Subdirectories);
    while (it.hasNext()) {
        const QString f = QDir(dir).relativeFilePath(it.next());
        if (!f.startsWith(".graspforge/") && f != "report.json")
            out << f;
    }
    out.sort();
    return out;
}

/// Files whose name carries a temporary suffix (<name>.tmp.<pid>).
inline QStringList temporaries(const QString& dir) {
    QStringList out;
    QDirIterator it(dir, QDir::Files | QDir::Hidden, QDirIterator::Subdirectories);
    while (it.hasNext()) {
        const QString f = it.next();
        if (f.contains(".tmp."))
            out << f;
    }
    return out;
}

} // namespace gftest
