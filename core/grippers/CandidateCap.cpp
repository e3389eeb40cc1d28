// Deterministic, spatially diverse candidate cap: greedy farthest-point sampling (Gonzalez 1985)
// over grasp centres and axes.
#include "internal/CandidateCap.h"
#include "core/grippers/Gripper.h"

#include <algorithm>
#include <limits>

namespace gf {

std::vector<int> farthestPointSubset(const std::vector<Vec3>& centers,
                                     const std::vector<Vec3>& axes, int n, double length) {
    const int size = int(centers.size());
    std::vector<int> out;
    if (n <= 0 || size == 0)
        return out;
    const bool haveAxes = axes.size() == centers.size();
    if (n >= size) {
        out.resize(std::size_t(size));
        for (int i = 0; i < size; ++i)
            out[std::size_t(i)] = i;
        return out;
    }
    auto dist = [&](int i, int j) {
        double d = (centers[std::size_t(i)] - centers[std::size_t(j)]).norm();
        if (haveAxes)
            d += length * (1.0 - std::abs(axes[std::size_t(i)].dot(axes[std::size_t(j)])));
        return d;
    };
    Vec3 centroid = Vec3::Zero();
    for (const Vec3& c : centers)
        centroid += c;
    centroid /= double(size);
    int first = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < size; ++i) {
        const double d = (centers[std::size_t(i)] - centroid).squaredNorm();
        if (d < best) { // strict: ties keep the smaller index
            best = d;
            first = i;
        }
    }
    out.reserve(std::size_t(n));
    std::vector<double> minDist(std::size_t(size), std::numeric_limits<double>::infinity());
    std::vector<char> chosen(std::size_t(size), 0);
    int cur = first;
    for (int k = 0; k < n; ++k) {
        out.push_back(cur);
        chosen[std::size_t(cur)] = 1;
        if (k + 1 == n)
            break;
        int next = -1;
        double far = -1;
        for (int i = 0; i < size; ++i) {
            if (chosen[std::size_t(i)])
                continue;
            minDist[std::size_t(i)] = std::min(minDist[std::size_t(i)], dist(i, cur));
            if (minDist[std::size_t(i)] > far) {
                far = minDist[std::size_t(i)];
                next = i;
            }
        }
        cur = next;
    }
    return out;
}

std::vector<int> farthestPointSubset(const std::vector<GraspCandidate>& candidates, int n,
                                     double length) {
    std::vector<Vec3> centers, axes;
    centers.reserve(candidates.size());
    axes.reserve(candidates.size());
    for (const GraspCandidate& c : candidates) {
        centers.push_back(c.center);
        const double len = c.axis.norm();
        axes.push_back(len > 0 ? Vec3(c.axis / len) : Vec3::Zero());
    }
    return farthestPointSubset(centers, axes, n, length);
}

} // namespace gf
