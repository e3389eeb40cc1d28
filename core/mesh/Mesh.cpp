#include "core/mesh/Mesh.h"

#include <limits>

namespace gf {

void TriMesh::updateDerived() {
    faceNormals.resize(faces.size());
    faceAreas.resize(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i) {
        const Face& f = faces[i];
        const Vec3 c = (vertices[std::size_t(f[1])] - vertices[std::size_t(f[0])])
                           .cross(vertices[std::size_t(f[2])] - vertices[std::size_t(f[0])]);
        const double n = c.norm();
        faceAreas[i] = 0.5 * n;
        faceNormals[i] = n > 0 ? Vec3(c / n) : Vec3::Zero();
    }
}

Vec3 TriMesh::bboxMin() const {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    for (const auto& v : vertices)
        lo = lo.cwiseMin(v);
    return vertices.empty() ? Vec3::Zero() : lo;
}

Vec3 TriMesh::bboxMax() const {
    Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
    for (const auto& v : vertices)
        hi = hi.cwiseMax(v);
    return vertices.empty() ? Vec3::Zero() : hi;
}

double TriMesh::bboxDiagonal() const {
    return (bboxMax() - bboxMin()).norm();
}

double TriMesh::area() const {
    double a = 0;
    for (double x : faceAreas)
        a += x;
    return a;
}

double torqueLength(const PreparedMesh& mesh) {
    if (mesh.mass.characteristicLength > 0)
        return mesh.mass.characteristicLength;
    const double half = 0.5 * mesh.mesh.bboxDiagonal();
    return half > 0 ? half : 1.0;
}

} // namespace gf
