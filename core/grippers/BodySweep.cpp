// The boxes of a gripper body's approach and closing sweeps (definitions in internal/BodySweep.h).
#include "internal/BodySweep.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"

#include <algorithm>
#include <cmath>

namespace gf::selection {
namespace {

/// The part's box at stroke position s: a cylinder by its bounding box.
OrientedBox partBox(const BodyPart& p, double s) {
    OrientedBox b;
    b.frame = p.at(s);
    b.half = p.shape == BodyShape::Box ? Vec3(0.5 * p.size)
                                       : Vec3(p.size.x(), p.size.x(), 0.5 * p.size.z());
    return b;
}

/// The axis of `b` along unit direction d (gripper frame); throws when none is.
int axisAlong(const OrientedBox& b, const Vec3& d, const std::string& role) {
    for (int a = 0; a < 3; ++a)
        if (std::abs(b.frame.linear().col(a).dot(d)) >= 1.0 - 1e-9)
            return a;
    throw Error("gripper body part '" + role + "': its sweep must run along one of its axes");
}

/// `b` extended by `length` along unit direction d (its face against d stays), then shrunk by
/// `clearance` on every side (a side shorter than 2 clearance becomes a face).
OrientedBox sweptAndShrunk(OrientedBox b, const Vec3& d, double length, double clearance,
                           const std::string& role) {
    const int a = axisAlong(b, d, role);
    b.half[a] += 0.5 * length;
    b.frame.translation() += 0.5 * length * d;
    b.half = (b.half.array() - clearance).max(0.0).matrix();
    return b;
}

} // namespace

std::vector<OrientedBox> sweepBoxes(const GripperBody& body, double clearance, double behind) {
    std::vector<OrientedBox> out;
    // Closing sweeps first (the fingers sit on the surface at the end of them), then the palm
    // and the approach of the fingers and the wrist.
    for (const BodyPart& p : body.parts) {
        const double travel = p.open.norm();
        if (travel > 0)
            out.push_back(
                sweptAndShrunk(partBox(p, 0.0), -p.open / travel, travel, clearance, p.role));
    }
    for (int palmFirst = 1; palmFirst >= 0; --palmFirst)
        for (const BodyPart& p : body.parts)
            if ((p.role == "palm") == bool(palmFirst))
                out.push_back(
                    sweptAndShrunk(partBox(p, 0.0), -Vec3::UnitZ(), behind, clearance, p.role));
    return out;
}

bool sweepFree(const std::vector<OrientedBox>& boxes, const Isometry& T, const RayScene& scene) {
    for (const OrientedBox& b : boxes) {
        OrientedBox placed = b;
        placed.frame = T * b.frame;
        if (scene.overlapsBox(placed))
            return false;
    }
    return true;
}

} // namespace gf::selection
