// The gripper's body as the export writes it (core/dataset/GripperBodyFile.h, docs/DATASET.md "The
// gripper's body"): the OBJ holds exactly the parts of the manifest's record, and the rule the
// record gives for a candidate ("at_candidate", the formulas of the docs) rebuilds the body the
// selection swept, finger for finger, on real candidates of the parallel jaw and the three-finger
// hand. Also: no file when export.gripper_mesh is off, an unwritable folder is named.
#include "core/common/Error.h"
#include "core/common/Sha256.h"
#include "core/dataset/GripperBodyFile.h"
#include "core/grippers/Gripper.h"
#include "core/mesh/Primitives.h"

#include <QtTest>

#include "support/Fixtures.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

using namespace gf;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct ObjPart {
    std::string name;
    std::vector<Vec3> vertices;
    std::vector<std::array<int, 3>> faces; ///< 1-based, global
};

std::vector<ObjPart> parseObj(const std::string& text) {
    std::vector<ObjPart> parts;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream l(line);
        std::string tag;
        l >> tag;
        if (tag == "o") {
            parts.push_back({});
            l >> parts.back().name;
        } else if (tag == "v") {
            Vec3 v;
            l >> v.x() >> v.y() >> v.z();
            parts.back().vertices.push_back(v);
        } else if (tag == "f") {
            std::array<int, 3> f{};
            l >> f[0] >> f[1] >> f[2];
            parts.back().faces.push_back(f);
        }
    }
    return parts;
}

Isometry isometryOf(const json& m) {
    Isometry T = Isometry::Identity();
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j)
            T.matrix()(i, j) = m[std::size_t(i)][std::size_t(j)].get<double>();
    return T;
}

Vec3 vecOf(const json& v) {
    return Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
}

/// Two 3 x 3 x 3 cm blocks 4 cm apart along x: the jaw squeezes each block and expands in the
/// gap between them; the three-finger hand grips a block.
TriMesh twoBlocks() {
    TriMesh out;
    for (double cx : {-0.035, 0.035}) {
        const TriMesh b = primitives::box(0.03, 0.03, 0.03);
        const int base = int(out.vertices.size());
        for (const Vec3& v : b.vertices)
            out.vertices.push_back(v + Vec3(cx, 0, 0));
        for (const auto& f : b.faces)
            out.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
    }
    return out;
}

/// Kept candidates of `type` on twoBlocks().
std::vector<GraspCandidate> candidates(const std::string& type, const Config& cfg) {
    static const gftest::Object o = gftest::makeObject(twoBlocks(), 1500, 3);
    const SelectionInput in{*o.mesh, *o.scene, o.samples, cfg, 5, false};
    return findGripper(type)->select(in, noTask()).candidates;
}

} // namespace

class TestGripperBodyFile : public QObject {
    Q_OBJECT

private slots:
    void objHoldsTheRecordsParts() {
        for (const std::string type : {"parallel_jaw", "three_finger", "vacuum"}) {
            Config cfg;
            cfg.gripper.type = type;
            const json rec = gripperBodyRecord(cfg);
            QVERIFY2(rec.is_object(), type.c_str());
            // The mesh's file record: the path, size and SHA-256 of the text written.
            const std::string obj = gripperObj(cfg);
            QCOMPARE(rec["mesh"].size(), std::size_t(3));
            QCOMPARE(rec["mesh"]["path"].get<std::string>(), "gripper/" + type + ".obj");
            QCOMPARE(rec["mesh"]["size"].get<long long>(), (long long)obj.size());
            QCOMPARE(rec["mesh"]["sha256"].get<std::string>(), sha256Hex(obj));
            const FileRecord fr = gripperMeshRecord(cfg);
            QVERIFY(fr == (FileRecord{"gripper/" + type + ".obj", (long long)obj.size(),
                                      sha256Hex(obj)}));
            const std::vector<ObjPart> parts = parseObj(obj);
            QCOMPARE(parts.size(), rec["parts"].size());
            int vertexBase = 0;
            for (std::size_t k = 0; k < parts.size(); ++k) {
                const json& p = rec["parts"][k];
                QCOMPARE(parts[k].name, p["role"].get<std::string>());
                const Isometry inv = isometryOf(p["T_gripper_part"]).inverse();
                const Vec3 size = vecOf(p["size"]);
                const bool box = p["shape"] == "box";
                // Every vertex on the part's surface (0.2 um: the OBJ's and the record's
                // rounding), the extremes reached.
                Vec3 reach = Vec3::Zero();
                for (const Vec3& v : parts[k].vertices) {
                    const Vec3 q = inv * v;
                    const Vec3 a = q.cwiseAbs();
                    if (box) {
                        QVERIFY((a - 0.5 * size).maxCoeff() < 2e-7);
                        QVERIFY(((a - 0.5 * size).cwiseAbs().minCoeff()) < 2e-7);
                    } else {
                        QVERIFY(std::hypot(q.x(), q.y()) < size.x() + 2e-7);
                        QVERIFY(a.z() < 0.5 * size.z() + 2e-7);
                    }
                    reach = reach.cwiseMax(a);
                }
                if (box)
                    QVERIFY((reach - 0.5 * size).norm() < 3e-7);
                // Faces index this part's vertices only.
                for (const auto& f : parts[k].faces)
                    for (int i : f)
                        QVERIFY(i > vertexBase && i <= vertexBase + int(parts[k].vertices.size()));
                vertexBase += int(parts[k].vertices.size());
                if (p.contains("contact")) {
                    QVERIFY(std::abs(vecOf(p["closing"]).norm() - 1.0) < 1e-6);
                    QVERIFY(p["role"].get<std::string>().rfind("finger", 0) == 0);
                }
            }
            QVERIFY(!rec["at_candidate"].get<std::string>().empty());
            // Deterministic text.
            QCOMPARE(gripperObj(cfg), gripperObj(cfg));
        }
    }

    void parallelJawRuleRebuildsTheSweptBody() {
        // docs/DATASET.md: move finger k of the open hand by s_k = (q_k - pad) . closing along
        // its closing direction (+ size[0] in expand mode), q_k its contact in the gripper frame.
        for (const std::string mode : {"squeeze", "expand"}) {
            Config cfg;
            cfg.gripper.parallel_jaw.modes = {mode};
            const Gripper* g = findGripper("parallel_jaw");
            const json rec = gripperBodyRecord(cfg);
            const std::vector<GraspCandidate> cs = candidates("parallel_jaw", cfg);
            QVERIFY2(cs.size() >= 5, mode.c_str());
            for (const GraspCandidate& c : cs) {
                const Isometry Tinv = g->pose(c).inverse();
                const GripperBody body = g->body(c, cfg);
                int fingers = 0;
                for (const json& p : rec["parts"]) {
                    Isometry placed = isometryOf(p["T_gripper_part"]);
                    if (p.contains("contact")) {
                        const Vec3 q = Tinv * c.contacts[p["contact"].get<std::size_t>()];
                        const Vec3 d = vecOf(p["closing"]);
                        double s = (q - vecOf(p["pad"])).dot(d);
                        if (c.mode == "expand")
                            s += p["size"][0].get<double>();
                        placed.translation() += s * d;
                        ++fingers;
                    }
                    const BodyPart* part = nullptr;
                    for (const BodyPart& b : body.parts)
                        if (b.role == p["role"].get<std::string>())
                            part = &b;
                    QVERIFY(part);
                    // The same box: centre and axes (an axis may be flipped: a box is symmetric).
                    QVERIFY2((placed.translation() - part->pose.translation()).norm() < 1e-6,
                             qPrintable(QString::fromStdString(part->role + " " + c.mode)));
                    for (int a = 0; a < 3; ++a)
                        QVERIFY(std::abs(std::abs(placed.linear().col(a).dot(
                                             part->pose.linear().col(a))) -
                                         1.0) < 1e-6);
                    QVERIFY((vecOf(p["size"]) - part->size).norm() < 1e-6);
                }
                QCOMPARE(fingers, 2);
            }
        }
    }

    void threeFingerRuleRebuildsTheSweptBody() {
        // The three-finger record's rule: finger k has x = -r_k, z = +z, centre
        // q_k + r_k t / 2 + (finger_reach - finger_length / 2) z; the palm's radius
        // max |q_k,xy| + t.
        Config cfg;
        cfg.gripper.type = "three_finger";
        const auto& tf = cfg.gripper.three_finger;
        const Gripper* g = findGripper("three_finger");
        const std::vector<GraspCandidate> cs = candidates("three_finger", cfg);
        QVERIFY(cs.size() >= 3);
        for (const GraspCandidate& c : cs) {
            const Isometry Tinv = g->pose(c).inverse();
            const GripperBody body = g->body(c, cfg);
            double reachOut = 0;
            for (const BodyPart& part : body.parts) {
                if (!part.finger())
                    continue;
                const Vec3 q = Tinv * c.contacts[std::size_t(part.contact)];
                const Vec3 r = Vec3(q.x(), q.y(), 0).normalized();
                reachOut = std::max(reachOut, std::hypot(q.x(), q.y()));
                const Vec3 centre = q + r * (0.5 * tf.finger_thickness) +
                                    Vec3::UnitZ() * (tf.finger_reach - 0.5 * tf.finger_length);
                QVERIFY((part.pose.translation() - centre).norm() < 1e-9);
                QVERIFY((part.pose.linear().col(0) + r).norm() < 1e-9);
                QVERIFY((part.pose.linear().col(2) - Vec3::UnitZ()).norm() < 1e-9);
                const double open = std::max(0.0, tf.max_aperture - std::hypot(q.x(), q.y()));
                QVERIFY((part.open - r * open).norm() < 1e-9);
            }
            for (const BodyPart& part : body.parts)
                if (part.role == "palm")
                    QVERIFY(std::abs(part.size.x() - (reachOut + tf.finger_thickness)) < 1e-9);
        }
    }

    void writtenAtomicallyOrNotAtAll() {
        const fs::path dir =
            fs::temp_directory_path() / ("gf_gripper_body_" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        Config cfg;
        const fs::path manifest = dir / "dataset.json";
        writeGripperMesh(dir, cfg, manifest);
        const fs::path file = dir / "gripper" / "parallel_jaw.obj";
        QVERIFY(fs::is_regular_file(file));
        QVERIFY(fileMatches(dir, gripperMeshRecord(cfg)));
        std::ifstream in(file);
        std::stringstream ss;
        ss << in.rdbuf();
        QCOMPARE(ss.str(), gripperObj(cfg));
        // Nothing but the file in its folder (no temporary left).
        int entries = 0;
        for (const auto& e : fs::directory_iterator(dir / "gripper")) {
            (void)e;
            ++entries;
        }
        QCOMPARE(entries, 1);
        // Off: no path, no record, no file.
        cfg.export_.gripper_mesh = false;
        QCOMPARE(gripperMeshPath(cfg), std::string());
        QVERIFY(gripperBodyRecord(cfg).is_null());
        const fs::path other = dir / "off";
        fs::create_directories(other);
        std::ofstream(other / "dataset.json") << "{}";
        writeGripperMesh(other, cfg, other / "dataset.json");
        QVERIFY(!fs::exists(other / "gripper"));
        QVERIFY(fs::exists(other / "dataset.json"));
        // A file where the folder must go: the error names it.
        cfg.export_.gripper_mesh = true;
        const fs::path blocked = dir / "blocked";
        fs::create_directories(blocked);
        std::ofstream(blocked / "gripper") << "x";
        try {
            writeGripperMesh(blocked, cfg, blocked / "dataset.json");
            QFAIL("no error");
        } catch (const Error& e) {
            QVERIFY2(std::string(e.what()).find("gripper") != std::string::npos, e.what());
        }
        fs::remove_all(dir);
    }

    /// The mesh is written before the run's first manifest: a manifest on disk never names a mesh
    /// other than the one in place. The same bytes are left alone (an earlier manifest stays); a
    /// mesh that must change (another gripper size, a damaged file) takes the earlier manifest,
    /// which records the old one, away first.
    void inPlaceBeforeAnyManifestNamesIt() {
        const fs::path dir =
            fs::temp_directory_path() / ("gf_gripper_order_" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        const fs::path manifest = dir / "dataset.json";
        const fs::path file = dir / "gripper" / "parallel_jaw.obj";
        Config cfg;
        writeGripperMesh(dir, cfg, manifest);
        std::ofstream(manifest) << "{\"earlier\": true}";
        const auto inode = [](const fs::path& f) {
            struct stat st {};
            return ::stat(f.c_str(), &st) == 0 ? st.st_ino : ino_t(0);
        };
        const ino_t first = inode(file);
        // Unchanged: neither the mesh nor the manifest is touched.
        writeGripperMesh(dir, cfg, manifest);
        QCOMPARE(inode(file), first);
        QVERIFY(fs::exists(manifest));
        // Another size: the manifest goes, then the new mesh is in place with its record.
        Config wider = cfg;
        wider.gripper.parallel_jaw.max_width += 0.01;
        QVERIFY(gripperMeshRecord(wider).sha256 != gripperMeshRecord(cfg).sha256);
        QVERIFY(!fileMatches(dir, gripperMeshRecord(wider)));
        writeGripperMesh(dir, wider, manifest);
        QVERIFY(!fs::exists(manifest));
        QVERIFY(fileMatches(dir, gripperMeshRecord(wider)));
        // A damaged mesh of the same size is rewritten too.
        std::ofstream(manifest) << "{}";
        std::string bytes = gripperObj(wider);
        bytes[bytes.find("\nv ") + 4] ^= 1;
        std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
        QVERIFY(!fileMatches(dir, gripperMeshRecord(wider)));
        writeGripperMesh(dir, wider, manifest);
        QVERIFY(!fs::exists(manifest));
        QVERIFY(fileMatches(dir, gripperMeshRecord(wider)));
        fs::remove_all(dir);
    }
};

QTEST_APPLESS_MAIN(TestGripperBodyFile)
#include "test_gripper_body_file.moc"
