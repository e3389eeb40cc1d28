// Uniform hash grid over points for fixed-radius neighbour queries (pair search, Poisson
// elimination, spacing statistics). Memory O(N); a query visits the cells overlapping the ball.
#pragma once

#include "core/common/Types.h"

#include <vector>

namespace gf {

class SpatialGrid {
public:
    /// `cell` is the cell edge; queries with radius <= cell visit at most 27 cells.
    SpatialGrid(const std::vector<Vec3>& points, double cell);

    /// Calls f(index) for every point within `radius` of p (including a point at p itself).
    template <class F> void forEachWithin(const Vec3& p, double radius, F&& f) const {
        const double r2 = radius * radius;
        const Eigen::Vector3i lo = cellOf(p - Vec3::Constant(radius));
        const Eigen::Vector3i hi = cellOf(p + Vec3::Constant(radius));
        for (int z = lo.z(); z <= hi.z(); ++z)
            for (int y = lo.y(); y <= hi.y(); ++y)
                for (int x = lo.x(); x <= hi.x(); ++x) {
                    const std::size_t c = cellIndex(x, y, z);
                    for (int k = start_[c]; k < start_[c + 1]; ++k) {
                        const int i = order_[std::size_t(k)];
                        if ((points_[std::size_t(i)] - p).squaredNorm() <= r2)
                            f(i);
                    }
                }
    }

    const std::vector<Vec3>& points() const { return points_; }

private:
    Eigen::Vector3i cellOf(const Vec3& p) const {
        Eigen::Vector3i c = ((p - origin_) / cell_).array().floor().cast<int>();
        return c.cwiseMax(0).cwiseMin(dims_ - Eigen::Vector3i::Ones());
    }
    std::size_t cellIndex(int x, int y, int z) const {
        return (std::size_t(z) * std::size_t(dims_.y()) + std::size_t(y)) * std::size_t(dims_.x()) +
               std::size_t(x);
    }

    std::vector<Vec3> points_;
    Vec3 origin_;
    double cell_;
    Eigen::Vector3i dims_;
    std::vector<int> start_; ///< CSR offsets per cell
    std::vector<int> order_; ///< point indices sorted by cell
};

} // namespace gf
