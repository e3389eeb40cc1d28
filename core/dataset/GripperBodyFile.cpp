// The gripper's body as the export writes it (definitions in GripperBodyFile.h).
#include "core/dataset/GripperBodyFile.h"

#include "core/common/Error.h"
#include "core/common/FileUtil.h"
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

} // namespace

std::string gripperMeshPath(const Config& cfg) {
    return meshPath(cfg, openHand(cfg));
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
    return {{"mesh", meshPath(cfg, body)},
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

void writeGripperMesh(const fs::path& outDir, const Config& cfg) {
    const GripperBody hand = openHand(cfg);
    const std::string rel = meshPath(cfg, hand);
    if (rel.empty())
        return;
    const fs::path file = outDir / rel;
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    if (ec)
        throw WriteError(file.parent_path().string() + ": cannot create the folder (" +
                         ec.message() + ")");
    writeFileAtomic(file, objText(cfg, hand));
}

} // namespace gf
