// Surface sampling (docs/DESIGN.md 3.2): random (area-uniform), Poisson-disk (sample elimination,
// Yuksel 2015) and curvature-weighted importance sampling. Deterministic for a seed, whatever the
// thread count.
#pragma once

#include "core/common/Task.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"

#include <cstdint>
#include <string>
#include <vector>

namespace gf {

struct SurfaceSample {
    Vec3 position = Vec3::Zero();
    Vec3 normal = Vec3::Zero(); ///< unit, outward
    int face = -1;
    double curvature = 0; ///< the configured curvature measure interpolated to the point (1/m)
};

struct SampleSet {
    std::vector<SurfaceSample> samples;
    std::string method;
    double minSpacing = 0;    ///< smallest distance between two samples
    double meanNearest = 0;   ///< mean nearest-neighbour distance
    double poissonRadius = 0; ///< target radius of the Poisson method (0 for others)
    double seconds = 0;
};

/// Sample `cfg.count` points with `cfg.method`. `seed` is the per-object sampling seed.
SampleSet sampleSurface(const PreparedMesh& mesh, const Config::sampling_t& cfg, std::uint64_t seed,
                        const TaskContext& task = noTask());

/// Nearest-neighbour statistics (min and mean distance), O(N) expected with a grid.
void spacingStats(const std::vector<SurfaceSample>& samples, double& minSpacing,
                  double& meanNearest);

/// Distance from each sample to its nearest other sample (0 for fewer than two samples); the
/// per-point data behind spacingStats, e.g. for the coefficient of variation of the spacing.
std::vector<double> nearestNeighbourDistances(const std::vector<SurfaceSample>& samples);

} // namespace gf
