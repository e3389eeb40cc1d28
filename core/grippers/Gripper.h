// A gripper is a plug-in of the selection stage: it turns surface samples into candidates through
// its filters (cheapest first, a candidate stops at the first filter it fails). New grippers are
// one class plus one line in GripperRegistry.cpp.
#pragma once

#include "core/common/Task.h"
#include "core/grasp/Candidate.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"
#include "core/sampling/Sampler.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gf {

class RayScene;

struct SelectionInput {
    const PreparedMesh& mesh;
    const RayScene& scene;
    const SampleSet& samples;
    const Config& config;
    std::uint64_t seed = 0;    ///< per-object selection seed (search order, cap ties)
    bool keepRejected = false; ///< record SelectionResult::rejected (GUI)
};

class Gripper {
public:
    virtual ~Gripper() = default;
    virtual std::string name() const = 0; ///< the gripper.type value
    virtual int contactCount() const = 0; ///< 1, 2 or 3
    /// Filter names in the order they run, with one-line descriptions.
    virtual std::vector<FilterStats> filters() const = 0;
    virtual SelectionResult select(const SelectionInput& in, const TaskContext& task) const = 0;
};

/// nullptr when the type is unknown.
std::unique_ptr<Gripper> makeGripper(const std::string& type);
std::vector<std::string> gripperTypes();

/// Deterministic farthest-point subset of `n` candidates (over centres and axes; `length`
/// scales the axis term). Returns indices in selection order; ties break by index.
std::vector<int> farthestPointSubset(const std::vector<GraspCandidate>& candidates, int n,
                                     double length);

} // namespace gf
