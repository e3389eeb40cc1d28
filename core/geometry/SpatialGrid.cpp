#include "core/geometry/SpatialGrid.h"

#include <algorithm>
#include <cmath>

namespace gf {

SpatialGrid::SpatialGrid(const std::vector<Vec3>& points, double cell) : points_(points) {
    Vec3 lo = Vec3::Constant(0), hi = Vec3::Constant(0);
    if (!points_.empty()) {
        lo = hi = points_[0];
        for (const auto& p : points_) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
    }
    // Bound the cell count so a tiny radius on a large object cannot exhaust memory: at most
    // ~8 cells per point (empty cells cost 4 bytes each).
    const double maxCells = std::max(1.0, 8.0 * double(points_.size()));
    const Vec3 ext = (hi - lo).cwiseMax(1e-12);
    cell_ = std::max(cell, 1e-12);
    while ((ext / cell_).array().ceil().prod() > maxCells)
        cell_ *= 1.5;
    origin_ = lo;
    dims_ = ((ext / cell_).array().floor().cast<int>() + 1).matrix();
    const std::size_t nCells =
        std::size_t(dims_.x()) * std::size_t(dims_.y()) * std::size_t(dims_.z());
    std::vector<int> count(nCells + 1, 0);
    std::vector<std::size_t> cellOfPoint(points_.size());
    for (std::size_t i = 0; i < points_.size(); ++i) {
        const Eigen::Vector3i c = cellOf(points_[i]);
        cellOfPoint[i] = cellIndex(c.x(), c.y(), c.z());
        ++count[cellOfPoint[i] + 1];
    }
    for (std::size_t c = 0; c < nCells; ++c)
        count[c + 1] += count[c];
    start_ = count;
    order_.resize(points_.size());
    std::vector<int> fill(count.begin(), count.end() - 1);
    for (std::size_t i = 0; i < points_.size(); ++i)
        order_[std::size_t(fill[cellOfPoint[i]]++)] = int(i);
}

} // namespace gf
