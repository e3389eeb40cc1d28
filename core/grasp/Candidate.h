// Grasp candidates and the selection funnel, common to every gripper (docs/DESIGN.md 3.3).
#pragma once

#include "core/common/Types.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace gf {

/// The outcome of one physics trial of a grasp (simulated_success): gravity along one direction.
struct TrialOutcome {
    Vec3 gravity = Vec3::Zero(); ///< unit direction of gravity, object frame
    bool success = false;
    double translation = 0; ///< m, largest centre-of-mass displacement after the grip settled
    double rotation = 0;    ///< deg, largest rotation after the grip settled
    /// "held"; "slipped" / "rotated" (moved or turned beyond the tolerance under gravity);
    /// "missed" (a fingertip never touched the object); "escaped" (the squeeze pushed the
    /// object out of the grip before gravity was applied); "released" (the suction broke);
    /// "shaken" (held under gravity, then moved or turned beyond the tolerance in the shake)
    std::string result;
};

/// A candidate's id: derived from what the grasp is (its gripper, its contacts' sample indices
/// and its variant), never from its position in a list, so the same grasp keeps its id across
/// recomputes and exports with the same inputs. Always in [0, 2^53): every JSON reader (double
/// precision included) keeps it exact.
using CandidateId = std::int64_t;
constexpr CandidateId kMaxCandidateId = (CandidateId(1) << 53) - 1;

/// One grasp in the object frame: g = (p1), (p1, p2) or (p1, p2, p3) by gripper.
struct GraspCandidate {
    CandidateId id = -1;             ///< content-derived (see CandidateId); -1 = not selected
    std::vector<Vec3> contacts;      ///< contact points, metres, object frame
    std::vector<Vec3> normals;       ///< outward unit surface normals at the contacts
    std::vector<int> samples;        ///< sample indices of the contacts (-1 when not a sample)
    Vec3 center = Vec3::Zero();      ///< grasp centre (midpoint of the contacts)
    Vec3 axis = Vec3::UnitX();       ///< parallel jaw: unit p1 -> p2; vacuum: cup axis
    Vec3 approach = Vec3::UnitZ();   ///< unit direction in which the gripper moves onto the object
    double width = 0;                ///< parallel jaw: |p2 - p1|
    std::string mode;                ///< parallel jaw: "squeeze" or "expand"
    std::vector<int> freeApproaches; ///< indices (of approach_count) of collision-free approaches
    std::map<std::string, double> metrics; ///< by metric name (ordered: deterministic output)
    std::vector<TrialOutcome> trials;      ///< per gravity direction, when simulated_success ran
    std::string status = "kept";           ///< "kept" or "pruned" (review)
};

/// A rejected pair/tuple, recorded compactly for the GUI: which samples, which filter.
struct Rejection {
    int samples[3] = {-1, -1, -1};
    int filter = -1; ///< index into SelectionResult::funnel
};

struct FilterStats {
    std::string name;        ///< e.g. "normal_opposition"
    std::string description; ///< one line, for the GUI and the dataset
    long long in = 0;
    long long out = 0;
    double seconds = 0; ///< wall time (reported, never part of the deterministic dataset)
};

struct SelectionResult {
    std::string gripper;
    std::vector<GraspCandidate> candidates; ///< kept, after the cap, in canonical order
    std::vector<FilterStats> funnel;        ///< in filter order
    long long survivedBeforeCap = 0;        ///< candidates that passed every filter
    bool earlyStopped = false;              ///< the search stopped at the early-stop budget
    std::vector<Rejection> rejected;        ///< only when requested
    double seconds = 0;
};

} // namespace gf
