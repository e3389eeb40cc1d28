// Parallel-jaw candidate selection (docs/DESIGN.md 3.3).
//
// Memory stays O(N + survivors): the pair search runs per sample over a spatial grid, and every
// pair goes through the filter chain right after it is found (per chunk of samples), so the set
// of all pairs never exists at once. The driver (seeded order, chunks, batches, early stop, cap,
// canonical order, ids) is the one every gripper shares: internal/SelectionDriver.h; this file
// supplies the pair search and the filters.
#include "core/grippers/ParallelJawGripper.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/geometry/SpatialGrid.h"
#include "core/grasp/Wrench.h"
#include "internal/BodySweep.h"
#include "internal/GripperText.h"
#include "internal/SelectionDriver.h"

#include <algorithm>
#include <cmath>

namespace gf {
namespace {

/// Pairs up to (1 + kSearchSlack) x max_width are produced by the pair search so that the width
/// filter sees (and the funnel reports) the pairs that are too wide: a user tuning max_width sees
/// how many candidates a wider gripper would gain (e.g. the demo cylinder's 0.10 m cap-to-cap
/// pairs for a 0.07 m jaw).
constexpr double kSearchSlack = 0.5;

enum Filter { kPairSearch = 0, kWidth = 1, kOpposition = 2, kForceClosure = 3, kApproach = 4 };
constexpr int kFilterCount = 5;
enum Mode { kSqueeze = 0, kExpand = 1 };

const char* modeName(int m) {
    return m == kSqueeze ? "squeeze" : "expand";
}

struct Params {
    double maxWidth = 0, minWidth = 0, jawDepth = 0, clearance = 0, mu = 0;
    double fingerWidth = 0, thickness = 0, reach = 0;
    double cosNormal = 1, cosAxis = 1, searchRadius = 0;
    int approachCount = 1;
    bool mode[2] = {false, false};
    std::vector<double> cosK, sinK; ///< approach angle table, theta_k = 2 pi k / K
};

Params makeParams(const Config& cfg) {
    const auto& g = cfg.gripper.parallel_jaw;
    Params p;
    p.maxWidth = g.max_width;
    p.minWidth = g.min_width;
    p.jawDepth = g.jaw_depth;
    p.clearance = g.clearance;
    p.mu = g.friction;
    p.fingerWidth = g.finger_width;
    p.thickness = g.finger_thickness;
    p.reach = g.finger_reach;
    if (!(p.fingerWidth > 0) || !(p.thickness > 0))
        throw ConfigError("gripper.parallel_jaw.finger_width and finger_thickness must be > 0");
    if (p.reach >= p.jawDepth)
        throw ConfigError("gripper.parallel_jaw.finger_reach (" + std::to_string(p.reach) +
                          ") must be less than jaw_depth (" + std::to_string(p.jawDepth) + ")");
    if (!(p.maxWidth > 0))
        throw ConfigError("gripper.parallel_jaw.max_width must be > 0 (got " +
                          std::to_string(p.maxWidth) + ")");
    if (p.minWidth > p.maxWidth)
        throw ConfigError("gripper.parallel_jaw.min_width (" + std::to_string(p.minWidth) +
                          ") must not exceed max_width (" + std::to_string(p.maxWidth) + ")");
    if (g.approach_count < 1)
        throw ConfigError("gripper.parallel_jaw.approach_count must be >= 1");
    p.cosNormal = std::cos(degToRad(g.max_normal_angle));
    p.cosAxis = std::cos(degToRad(g.max_axis_angle));
    p.searchRadius = p.maxWidth * (1.0 + kSearchSlack);
    p.approachCount = g.approach_count;
    for (const std::string& m : g.modes) {
        if (m == "squeeze")
            p.mode[kSqueeze] = true;
        else if (m == "expand")
            p.mode[kExpand] = true;
        else
            throw ConfigError("gripper.parallel_jaw.modes: unknown mode '" + m +
                              "' (expected squeeze or expand)");
    }
    if (!p.mode[kSqueeze] && !p.mode[kExpand])
        throw ConfigError("gripper.parallel_jaw.modes is empty (expected squeeze and/or expand)");
    for (int k = 0; k < p.approachCount; ++k) {
        const double t = 2.0 * kPi * double(k) / double(p.approachCount);
        p.cosK.push_back(std::cos(t));
        p.sinK.push_back(std::sin(t));
    }
    return p;
}

/// One oriented pair: contacts with outward unit normals, unit axis p1 -> p2, width, mode.
struct PairGeom {
    Vec3 p1, n1, p2, n2, u;
    double w = 0;
    int mode = kSqueeze;
};

bool passWidth(const PairGeom& g, const Params& P) {
    return g.w >= P.minWidth && g.w <= P.maxWidth;
}

// Normal opposition, axis alignment and mode consistency. Squeeze: each outward normal points
// away from the other contact (n1.u < 0, n2.u > 0); expand: towards it.
bool passOpposition(const PairGeom& g, const Params& P) {
    if (!P.mode[g.mode])
        return false;
    if (-g.n1.dot(g.n2) < P.cosNormal)
        return false;
    const double a1 = g.n1.dot(g.u), a2 = g.n2.dot(g.u);
    if (g.mode == kSqueeze)
        return a1 < 0 && a2 > 0 && -a1 >= P.cosAxis && a2 >= P.cosAxis;
    return a1 > 0 && a2 < 0 && a1 >= P.cosAxis && -a2 >= P.cosAxis;
}

bool passForceClosure(const PairGeom& g, const Params& P) {
    // The fingers push along the inward normals.
    return twoContactForceClosure(g.p1, -g.n1, g.p2, -g.n2, P.mu);
}

/// The hand's body in the gripper frame (x = grasp axis p1 -> p2, z = approach, origin between
/// the contacts) for contacts `w` apart in mode `mode`. Each finger is a box of thickness (x),
/// finger_width (y) and jaw_depth (z), its tip finger_reach past the contacts; its pad face lies
/// on its contact at the end of the stroke. Squeeze: the fingers start at the max-width opening
/// and close along the axis onto the contacts; expand: they start together at the centre and open
/// onto the contacts from inside. The palm joins the finger bases across the whole opening (a box
/// max_width + 2 thickness long, finger_width wide, thickness deep); the wrist is a 1.5 thickness
/// square bar 0.04 m long behind it.
GripperBody jawBody(double w, int mode, const Params& P) {
    const double t = P.thickness, L = P.jawDepth;
    const double zc = P.reach - 0.5 * L;
    Isometry flip = Isometry::Identity(); // x -> -x, y -> -y: a finger closing along -x
    flip.linear() = Eigen::AngleAxisd(kPi, Vec3::UnitZ()).toRotationMatrix();
    GripperBody b;
    for (int k = 0; k < 2; ++k) {
        const double side = k == 0 ? -1.0 : 1.0; // contact k lies at x = side w / 2
        BodyPart f;
        f.role = "finger" + std::to_string(k);
        f.contact = k;
        f.pad = Vec3(side * 0.5 * w, 0, 0);
        f.size = Vec3(t, P.fingerWidth, L);
        double x = 0, travel = 0;
        bool closesAlongX = false;
        if (mode == kSqueeze) {
            x = side * (0.5 * w + 0.5 * t);
            travel = std::max(0.0, 0.5 * (P.maxWidth - w));
            closesAlongX = k == 0;
        } else {
            x = side * (0.5 * w - 0.5 * t);
            travel = std::max(0.0, 0.5 * w - t);
            closesAlongX = k == 1;
        }
        f.pose = closesAlongX ? Isometry::Identity() : flip;
        f.pose.translation() = Vec3(x, 0, zc);
        // Open = the closed position moved back against the closing direction.
        f.open = -f.pose.linear().col(0) * travel;
        b.parts.push_back(f);
    }
    BodyPart palm;
    palm.role = "palm";
    palm.size = Vec3(P.maxWidth + 2 * t, P.fingerWidth, t);
    palm.pose.translation() = Vec3(0, 0, P.reach - L - 0.5 * t);
    b.parts.push_back(palm);
    BodyPart wrist;
    wrist.role = "wrist";
    wrist.size = Vec3(1.5 * t, 1.5 * t, 0.04);
    wrist.pose.translation() = Vec3(0, 0, P.reach - L - t - 0.02);
    b.parts.push_back(wrist);
    return b;
}

/// Approach-collision filter. Fills the free direction indices and the representative one (the
/// middle of the widest circular run of free directions; ties -> smallest run start; all free ->
/// direction 0). Returns false when no direction is free.
bool passApproach(const PairGeom& g, const Params& P, const RayScene& scene,
                  std::vector<int>& freeIdx, int& rep) {
    freeIdx.clear();
    const int K = P.approachCount;
    const Vec3 e1 = anyPerpendicular(g.u);
    const Vec3 e2 = g.u.cross(e1);
    const Vec3 m = 0.5 * (g.p1 + g.p2);
    // The body's swept boxes in the gripper frame, placed once per approach direction; the
    // approach boxes reach back past the whole mesh (the contacts lie on it, so the hand is within
    // its own extent of the mesh's bounding box).
    const double behind =
        (scene.boundsMax() - scene.boundsMin()).norm() + P.maxWidth + 2.0 * P.jawDepth + 0.1;
    const std::vector<OrientedBox> boxes =
        selection::sweepBoxes(jawBody(g.w, g.mode, P), P.clearance, behind);
    std::vector<char> isFree(std::size_t(K), 0);
    for (int k = 0; k < K; ++k) {
        const Vec3 a = P.cosK[std::size_t(k)] * e1 + P.sinK[std::size_t(k)] * e2;
        if (selection::sweepFree(boxes, frameFromZ(m, a, g.u), scene)) {
            isFree[std::size_t(k)] = 1;
            freeIdx.push_back(k);
        }
    }
    if (freeIdx.empty())
        return false;
    if (int(freeIdx.size()) == K) {
        rep = 0;
        return true;
    }
    int bestStart = -1, bestLen = 0;
    for (int s = 0; s < K; ++s) {
        if (!isFree[std::size_t(s)] || isFree[std::size_t((s + K - 1) % K)])
            continue; // not the start of a run
        int len = 0;
        while (len < K && isFree[std::size_t((s + len) % K)])
            ++len;
        if (len > bestLen) {
            bestLen = len;
            bestStart = s;
        }
    }
    rep = (bestStart + (bestLen - 1) / 2) % K;
    return true;
}

Vec3 approachVector(const Vec3& u, int k, const Params& P) {
    const Vec3 e1 = anyPerpendicular(u);
    const Vec3 e2 = u.cross(e1);
    return P.cosK[std::size_t(k)] * e1 + P.sinK[std::size_t(k)] * e2;
}

void fillCandidate(const PairGeom& g, const std::vector<int>& freeIdx, int rep, const Params& P,
                   GraspCandidate& c) {
    c.contacts = {g.p1, g.p2};
    c.normals = {g.n1, g.n2};
    c.center = 0.5 * (g.p1 + g.p2);
    c.axis = g.u;
    c.approach = approachVector(g.u, rep, P);
    c.width = g.w;
    c.mode = modeName(g.mode);
    c.freeApproaches = freeIdx;
}

/// One proposal: samples i < j, the mode, and (once approach_collision passed) the free
/// approach indices and the representative one.
struct PairProposal {
    int i = 0, j = 0, mode = kSqueeze;
    int rep = 0;
    std::vector<int> freeIdx;
};

/// The parallel jaw's candidate search for selection::runSelection: the pair search (filter 0)
/// and the filter chain.
struct Search {
    using Proposal = PairProposal;
    Params P;
    const selection::SampleArrays& a;
    SpatialGrid grid;
    const RayScene& scene;

    Search(const Params& params, const selection::SampleArrays& arrays, const RayScene& s)
        : P(params), a(arrays), grid(arrays.pos, params.searchRadius), scene(s) {}

    PairGeom geom(const Proposal& r) const {
        PairGeom g;
        g.p1 = a.pos[std::size_t(r.i)];
        g.n1 = a.nrm[std::size_t(r.i)];
        g.p2 = a.pos[std::size_t(r.j)];
        g.n2 = a.nrm[std::size_t(r.j)];
        const Vec3 d = g.p2 - g.p1;
        g.w = d.norm();
        g.u = d / g.w;
        g.mode = r.mode;
        return g;
    }

    // Pairs of sample i: samples j within the search radius whose direction from i lies in i's
    // axis cone (squeeze: around -n_i, expand: around n_i). A pair whose cones contain each other
    // is produced only from its smaller index, so each pair is produced exactly once.
    bool generate(int i, std::vector<Proposal>& out) const {
        if (!a.valid[std::size_t(i)])
            return true;
        const Vec3& pi = a.pos[std::size_t(i)];
        const Vec3& ni = a.nrm[std::size_t(i)];
        grid.forEachWithin(pi, P.searchRadius, [&](int j) {
            if (j == i || !a.valid[std::size_t(j)])
                return;
            const Vec3 d = a.pos[std::size_t(j)] - pi;
            const double len = d.norm();
            if (!(len > 0))
                return;
            const Vec3 dir = d / len;
            const double ci = ni.dot(dir), cj = a.nrm[std::size_t(j)].dot(dir);
            for (int m = 0; m < 2; ++m) {
                if (!P.mode[m])
                    continue;
                const double s = m == kSqueeze ? -1.0 : 1.0;
                if (s * ci < P.cosAxis)
                    continue; // not in i's cone
                const bool inJCone = -s * cj >= P.cosAxis;
                if (inJCone && j < i)
                    continue; // produced from j
                Proposal r;
                r.i = std::min(i, j);
                r.j = std::max(i, j);
                r.mode = m;
                out.push_back(std::move(r));
            }
        });
        return true; // a sample without partners is no rejection: pairs are the unit
    }

    bool pass(int filter, Proposal& r) const {
        const PairGeom g = geom(r);
        switch (filter) {
        case kWidth:
            return passWidth(g, P);
        case kOpposition:
            return passOpposition(g, P);
        case kForceClosure:
            return passForceClosure(g, P);
        case kApproach:
            return passApproach(g, P, scene, r.freeIdx, r.rep);
        default:
            return false;
        }
    }

    selection::CandidateKey key(const Proposal& r) const { return {{r.i, r.j, -1}, r.mode}; }
    Vec3 capCenter(const Proposal& r) const {
        return 0.5 * (a.pos[std::size_t(r.i)] + a.pos[std::size_t(r.j)]);
    }
    Vec3 capAxis(const Proposal& r) const {
        return (a.pos[std::size_t(r.j)] - a.pos[std::size_t(r.i)]).normalized();
    }
    void fill(const Proposal& r, GraspCandidate& c) const {
        fillCandidate(geom(r), r.freeIdx, r.rep, P, c);
        c.samples = {r.i, r.j};
    }
};

std::vector<FilterStats> filterList() {
    return {
        {"pair_search",
         "Pairs of samples within 1.5 x max_width whose axis lies in the first contact's axis "
         "cone (spatial grid, never all N^2 pairs)",
         0, 0, 0},
        {"width", "min_width <= |p1p2| <= max_width", 0, 0, 0},
        {"normal_opposition",
         "angle(n1, -n2) <= max_normal_angle, both axis angles <= max_axis_angle, and the normals "
         "match the mode (squeeze: pointing away from the other contact; expand: towards it)",
         0, 0, 0},
        {"force_closure",
         "Both axis angles <= atan(friction): two frictional point contacts in force closure "
         "(Nguyen 1988)",
         0, 0, 0},
        {"approach_collision",
         "At least one of approach_count directions around the axis lets the open hand's body "
         "(finger boxes, palm, wrist) come in along the approach and the finger boxes close "
         "onto the contacts without entering the mesh deeper than clearance (exact: every swept "
         "box, shrunk by clearance, against the triangles)",
         0, 0, 0},
    };
}

} // namespace

std::vector<FilterStats> ParallelJawGripper::filters() const {
    return filterList();
}

int ParallelJawGripper::classifyPair(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                                     const RayScene& scene, const Config& cfg,
                                     GraspCandidate* out) const {
    const Params P = makeParams(cfg);
    PairGeom g;
    g.p1 = p1;
    g.p2 = p2;
    const Vec3 d = p2 - p1;
    g.w = d.norm();
    if (!(g.w > 0) || g.w > P.searchRadius || !p1.allFinite() || !p2.allFinite())
        return kPairSearch;
    if (!(n1.norm() > 0) || !(n2.norm() > 0) || !n1.allFinite() || !n2.allFinite())
        return kPairSearch;
    g.u = d / g.w;
    g.n1 = n1.normalized();
    g.n2 = n2.normalized();
    // The mode follows from the first normal's direction relative to the axis; a mode that is
    // not enabled fails the normal-opposition filter.
    g.mode = g.n1.dot(g.u) < 0 ? kSqueeze : kExpand;
    if (!passWidth(g, P))
        return kWidth;
    if (!passOpposition(g, P))
        return kOpposition;
    if (!passForceClosure(g, P))
        return kForceClosure;
    std::vector<int> freeIdx;
    int rep = 0;
    if (!passApproach(g, P, scene, freeIdx, rep))
        return kApproach;
    if (out) {
        fillCandidate(g, freeIdx, rep, P, *out);
        out->samples = {-1, -1};
    }
    return -1;
}

SelectionResult ParallelJawGripper::select(const SelectionInput& in,
                                           const TaskContext& task) const {
    const Params P = makeParams(in.config);
    return selection::runSelection(*this, in, task, [&](const selection::SampleArrays& arrays) {
        return Search(P, arrays, in.scene);
    });
}

std::string ParallelJawGripper::description() const {
    return "Parallel-jaw gripper: two fingers close along the grasp axis onto two contacts "
           "(squeeze) or open onto them from inside (expand)";
}

double ParallelJawGripper::friction(const Config& cfg) const {
    return cfg.gripper.parallel_jaw.friction;
}

PhysicsHand ParallelJawGripper::physicsHand(const GraspCandidate& c, const Config& cfg) const {
    // The body's finger boxes, closing along the grasp axis: towards the other contact in
    // squeeze mode, away from it in expand mode.
    if (c.contacts.size() != 2 || c.normals.size() != 2)
        return PhysicsHand{{}, std::nullopt, friction(cfg)};
    return bodyHand(c, body(c, cfg), pose(c), friction(cfg));
}

GripperBody ParallelJawGripper::body(const GraspCandidate& c, const Config& cfg) const {
    if (c.contacts.size() != 2)
        return {};
    const Params P = makeParams(cfg);
    return jawBody(c.width, c.mode == "expand" ? kExpand : kSqueeze, P);
}

GripperBody ParallelJawGripper::openBody(const Config& cfg) const {
    const Params P = makeParams(cfg);
    return jawBody(P.maxWidth, kSqueeze, P);
}

Isometry ParallelJawGripper::pose(const GraspCandidate& c) const {
    // Origin between the contacts, z along the approach, x along the grasp axis p1 -> p2. The
    // approach is perpendicular to the axis by construction; frameFromZ keeps z exact and
    // re-orthogonalizes x against round-off.
    return frameFromZ(c.center, c.approach, c.axis);
}

GripperFrameInfo ParallelJawGripper::frame() const {
    GripperFrameInfo f;
    f.origin = "the tool centre point: the midpoint of the two contacts, where the closed "
               "fingertips meet the object";
    f.x = "the grasp axis, unit vector from contact 1 to contact 2 (the jaws close along it)";
    f.y = "z x x, along the breadth of the finger pads";
    f.z = kZIsApproach;
    f.freeApproaches =
        "indices k of approach_count directions a_k = cos(t) e1 + sin(t) e2, t = 2 pi k / "
        "approach_count, around the grasp axis u (object frame), with e1 = "
        "anyPerpendicular(u) = normalize(u x r), r the first of the object-frame axes x, y, z "
        "whose component |u_i| < 0.57, and e2 = u x e1; the candidate's approach is one of "
        "them";
    f.graspnet = "GraspNet-1Billion: its x is the approach (our z), its y the jaw closing "
                 "axis (our x), its z our y: R_graspnet = R_ours * [[0,1,0],[0,0,1],[1,0,0]]; "
                 "its translation is the grasp point between the fingers, the fingertips "
                 "reaching its `depth` beyond it along the approach: t_graspnet = origin - "
                 "depth * z";
    f.acronym = "ACRONYM (Franka hand): the same axes (x closing, z approach), origin at the "
                "hand's wrist frame behind the fingers: T_acronym = T_object_gripper * "
                "Translation(0, 0, -d), d = 0.1034 m (the Franka hand's fingertip centre) "
                "for its grasps";
    f.body = "at a candidate, finger part k moves along its closing direction (gripper frame) "
             "by s = (T_object_gripper^-1 * contacts[contact] - pad) . closing, which puts its "
             "pad on its contact (s = (max_width - width) / 2); in expand mode the finger box lies "
             "on the inner side of its contact: move it by s + size[0]. The palm and the wrist do "
             "not move";
    return f;
}

std::vector<std::pair<std::string, double>>
ParallelJawGripper::recordParameters(const Config& cfg) const {
    const auto& p = cfg.gripper.parallel_jaw;
    return {{"approach_count", p.approach_count},
            {"max_width", p.max_width},
            {"finger_length", p.jaw_depth}};
}

std::vector<CandidateColumn> ParallelJawGripper::columns() const {
    return {{"width", "width (m)", "Distance between the contacts |p2 - p1|", false},
            {"mode", "mode",
             "squeeze (the jaws close on the object) or expand (they open inside "
             "a hole)",
             true}};
}

double ParallelJawGripper::columnValue(const GraspCandidate& c, const std::string& column) const {
    if (column == "width")
        return c.width;
    if (column == "mode")
        return c.mode == "expand" ? 1 : 0;
    return Gripper::columnValue(c, column);
}

std::string ParallelJawGripper::columnText(const GraspCandidate& c,
                                           const std::string& column) const {
    return column == "mode" ? c.mode : std::string();
}

std::string ParallelJawGripper::summary(const GraspCandidate& c, const Config& cfg,
                                        const RayScene*) const {
    const auto& g = cfg.gripper.parallel_jaw;
    return "width " + formatFixed(c.width, 4) + " m (jaw max " + formatShort(g.max_width) +
           " m, depth " + formatShort(g.jaw_depth) + " m), " + c.mode;
}

} // namespace gf
