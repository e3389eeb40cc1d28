// The gripper's body as the export writes it (definitions in GripperBodyFile.h).
#include "core/dataset/GripperBodyFile.h"

#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/common/Sha256.h"
#include "core/dataset/Publish.h"
#include "core/dataset/Records.h"
#include "core/grasp/Hand.h"
#include "core/grippers/Gripper.h"

#include <cstdio>

namespace gf {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

GripperBody openHand(const Config& cfg) {
    if (!cfg.export_.gripper_mesh)
        return {};
    const Gripper* g = findGripper(cfg.gripper.type);
    return g ? g->openBody(cfg) : GripperBody{};
}

/// The mesh's path for a hand already built (empty hand: no mesh).
std::string meshPath(const Config& cfg, const GripperBody& hand) {
    return hand.empty() ? std::string() : "gripper/" + cfg.gripper.type + ".obj";
}

/// The OBJ text of `hand`.
std::string objText(const Config& cfg, const GripperBody& hand);

/// The record of `text` written at `rel`.
FileRecord recordOf(const std::string& rel, const std::string& text) {
    return {rel, (long long)text.size(), sha256Hex(text)};
}

} // namespace

std::string gripperMeshPath(const Config& cfg) {
    return meshPath(cfg, openHand(cfg));
}

FileRecord gripperMeshRecord(const Config& cfg) {
    const GripperBody hand = openHand(cfg);
    const std::string rel = meshPath(cfg, hand);
    return rel.empty() ? FileRecord{} : recordOf(rel, objText(cfg, hand));
}

json gripperBodyRecord(const Config& cfg) {
    const GripperBody body = openHand(cfg);
    if (body.empty())
        return nullptr;
    json parts = json::array();
    for (const BodyPart& p : body.parts) {
        json j = {{"role", p.role},
                  {"shape", p.shape == BodyShape::Box ? "box" : "cylinder"},
                  {"size", jsonVec(p.size, quantum::kPosition)},
                  {"T_gripper_part", jsonMatrix(p.pose.matrix())}};
        if (p.finger()) {
            j["contact"] = p.contact;
            j["closing"] = jsonVec(p.pose.linear().col(0), quantum::kUnit);
            j["pad"] = jsonVec(p.pad, quantum::kPosition);
        }
        parts.push_back(std::move(j));
    }
    const FileRecord mesh = recordOf(meshPath(cfg, body), objText(cfg, body));
    return {{"mesh", {{"path", mesh.path}, {"size", mesh.size}, {"sha256", mesh.sha256}}},
            {"hand", "the hand at its widest grasp in the gripper frame (the parallel jaw's "
                     "fingers max_width apart, the three-finger hand's on contacts max_aperture / "
                     "2 from its centre); the mesh holds the same parts, one OBJ object per part, "
                     "in this order"},
            {"shapes",
             "box: edges size[0], size[1], size[2] along the part frame's x, y, z, centred "
             "at its origin; cylinder: radius size[0], height size[2] along its z"},
            {"at_candidate", findGripper(cfg.gripper.type)->frame().body},
            {"parts", std::move(parts)}};
}

std::string gripperObj(const Config& cfg) {
    return objText(cfg, openHand(cfg));
}

namespace {

std::string objText(const Config& cfg, const GripperBody& body) {
    std::string out = "# GraspForge gripper body: " + cfg.gripper.type +
                      ", open hand, gripper frame (metres; z along the approach)\n";
    int base = 1;
    char line[128];
    for (const BodyPart& p : body.parts) {
        GripperBody one;
        one.parts = {p};
        const BodyMesh m = bodyMesh(one, 1.0);
        out += "o " + p.role + "\n";
        for (const Vec3& v : m.vertices) {
            std::snprintf(line, sizeof line, "v %.7f %.7f %.7f\n", roundTo(v.x(), 1e-7) + 0.0,
                          roundTo(v.y(), 1e-7) + 0.0, roundTo(v.z(), 1e-7) + 0.0);
            out += line;
        }
        for (const auto& f : m.faces) {
            std::snprintf(line, sizeof line, "f %d %d %d\n", base + f[0], base + f[1], base + f[2]);
            out += line;
        }
        base += int(m.vertices.size());
    }
    return out;
}

} // namespace

void writeGripperMesh(const fs::path& outDir, const Config& cfg, const fs::path& manifest) {
    const GripperBody hand = openHand(cfg);
    const std::string rel = meshPath(cfg, hand);
    if (rel.empty())
        return;
    const std::string text = objText(cfg, hand);
    if (fileMatches(outDir, recordOf(rel, text)))
        return;
    std::error_code ec;
    if (fs::exists(manifest, ec) && !fs::remove(manifest, ec))
        throw WriteError(manifest.string() + ": cannot be removed before the gripper mesh " + rel +
                         " changes (" + ec.message() + ")");
    const fs::path file = outDir / rel;
    fs::create_directories(file.parent_path(), ec);
    if (ec)
        throw WriteError(file.parent_path().string() + ": cannot create the folder (" +
                         ec.message() + ")");
    // Durable: the manifest written next must not reach the disk before the mesh it records.
    writeFileAtomic(file, text, true);
}

} // namespace gf
