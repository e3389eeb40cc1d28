#include "core/mesh/Primitives.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace gf::primitives {
namespace {

int addVertex(TriMesh& m, const Vec3& p) {
    m.vertices.push_back(p);
    return int(m.vertices.size()) - 1;
}

/// A grid of (n+1) x (n+1) vertices over the quad origin + s u + t v, s, t in [0, 1], with
/// triangles oriented along u x v. Vertices shared with neighbouring quads are merged by `weld`.
void addQuad(TriMesh& m, const Vec3& origin, const Vec3& u, const Vec3& v, int n) {
    const int base = int(m.vertices.size());
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            addVertex(m, origin + u * (double(i) / n) + v * (double(j) / n));
    auto idx = [&](int i, int j) { return base + j * (n + 1) + i; };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            m.faces.push_back({idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)});
            m.faces.push_back({idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)});
        }
}

/// Merge vertices at identical positions (primitives are built face by face).
void weld(TriMesh& m) {
    std::map<std::array<long long, 3>, int> index;
    std::vector<int> remap(m.vertices.size());
    std::vector<Vec3> out;
    const double q = 1e-9;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        const Vec3& p = m.vertices[i];
        const std::array<long long, 3> key = {std::llround(p.x() / q), std::llround(p.y() / q),
                                              std::llround(p.z() / q)};
        const auto it = index.find(key);
        if (it == index.end()) {
            index[key] = int(out.size());
            remap[i] = int(out.size());
            out.push_back(p);
        } else {
            remap[i] = it->second;
        }
    }
    for (auto& f : m.faces)
        for (auto& k : f)
            k = remap[std::size_t(k)];
    m.vertices = std::move(out);
}

} // namespace

TriMesh sphere(double radius, int subdivisions) {
    TriMesh m;
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    const Vec3 ico[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                          {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                          {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (const auto& p : ico)
        m.vertices.push_back(p.normalized());
    m.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
               {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            const auto key = std::minmax(a, b);
            const auto it = mid.find(key);
            if (it != mid.end())
                return it->second;
            const int k = addVertex(
                m, (m.vertices[std::size_t(a)] + m.vertices[std::size_t(b)]).normalized());
            mid[key] = k;
            return k;
        };
        std::vector<Face> faces;
        faces.reserve(m.faces.size() * 4);
        for (const auto& f : m.faces) {
            const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
            faces.push_back({f[0], a, c});
            faces.push_back({f[1], b, a});
            faces.push_back({f[2], c, b});
            faces.push_back({a, b, c});
        }
        m.faces = std::move(faces);
    }
    for (auto& v : m.vertices)
        v *= radius;
    m.updateDerived();
    return m;
}

TriMesh box(double sx, double sy, double sz, int n) {
    n = std::max(1, n);
    TriMesh m;
    const Vec3 h(sx / 2, sy / 2, sz / 2);
    const Vec3 X(sx, 0, 0), Y(0, sy, 0), Z(0, 0, sz);
    // Each face: origin corner and two edges whose cross product points outward.
    addQuad(m, Vec3(-h.x(), -h.y(), h.z()), X, Y, n);  // +z
    addQuad(m, Vec3(-h.x(), h.y(), -h.z()), X, -Y, n); // -z
    addQuad(m, Vec3(h.x(), -h.y(), -h.z()), Y, Z, n);  // +x
    addQuad(m, Vec3(-h.x(), h.y(), -h.z()), -Y, Z, n); // -x
    addQuad(m, Vec3(h.x(), h.y(), -h.z()), -X, Z, n);  // +y
    addQuad(m, Vec3(-h.x(), -h.y(), -h.z()), X, Z, n); // -y
    weld(m);
    m.updateDerived();
    return m;
}

TriMesh cylinder(double radius, double height, int segments, int rings) {
    segments = std::max(3, segments);
    rings = std::max(1, rings);
    TriMesh m;
    const double h = height / 2;
    // Side: (rings + 1) circles of vertices.
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const double a = 2 * kPi * s / segments;
            addVertex(m, Vec3(radius * std::cos(a), radius * std::sin(a), -h + height * r / rings));
        }
    auto ring = [&](int r, int s) { return r * segments + (s % segments); };
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            m.faces.push_back({ring(r, s), ring(r, s + 1), ring(r + 1, s + 1)});
            m.faces.push_back({ring(r, s), ring(r + 1, s + 1), ring(r + 1, s)});
        }
    const int bottom = addVertex(m, Vec3(0, 0, -h));
    const int top = addVertex(m, Vec3(0, 0, h));
    for (int s = 0; s < segments; ++s) {
        m.faces.push_back({bottom, ring(0, s + 1), ring(0, s)});
        m.faces.push_back({top, ring(rings, s), ring(rings, s + 1)});
    }
    m.updateDerived();
    return m;
}

TriMesh torus(double R, double r, int majorSegments, int minorSegments) {
    TriMesh m;
    const int M = std::max(3, majorSegments), N = std::max(3, minorSegments);
    for (int i = 0; i < M; ++i)
        for (int j = 0; j < N; ++j) {
            const double u = 2 * kPi * i / M, v = 2 * kPi * j / N;
            addVertex(m, Vec3((R + r * std::cos(v)) * std::cos(u),
                              (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)));
        }
    auto idx = [&](int i, int j) { return (i % M) * N + (j % N); };
    for (int i = 0; i < M; ++i)
        for (int j = 0; j < N; ++j) {
            m.faces.push_back({idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)});
            m.faces.push_back({idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)});
        }
    m.updateDerived();
    return m;
}

TriMesh plate(double sx, double sy, double thickness) {
    // Subdivided so that ray queries and samples see a reasonable tessellation.
    return box(sx, sy, thickness, 4);
}

namespace {
/// Extrude a simple polygon (counter-clockwise in xy) from z = 0 to z = depth; caps fan-
/// triangulated from vertex 0, which is valid for the star-shaped outlines used here.
TriMesh extrude(const std::vector<Vec2>& outline, double depth, const std::vector<Face>& cap) {
    TriMesh m;
    const int n = int(outline.size());
    for (const auto& p : outline)
        addVertex(m, Vec3(p.x(), p.y(), 0));
    for (const auto& p : outline)
        addVertex(m, Vec3(p.x(), p.y(), depth));
    for (const auto& f : cap) {
        m.faces.push_back({f[0], f[2], f[1]});             // bottom faces -z
        m.faces.push_back({f[0] + n, f[1] + n, f[2] + n}); // top faces +z
    }
    for (int i = 0; i < n; ++i) {
        const int j = (i + 1) % n;
        m.faces.push_back({i, j, j + n});
        m.faces.push_back({i, j + n, i + n});
    }
    m.updateDerived();
    return m;
}
} // namespace

TriMesh lShape(double legLength, double thickness, double depth) {
    const double L = legLength, t = thickness;
    // Outline CCW: (0,0) (L,0) (L,t) (t,t) (t,L) (0,L); caps as two rectangles of triangles.
    const std::vector<Vec2> outline = {{0, 0}, {L, 0}, {L, t}, {t, t}, {t, L}, {0, L}};
    const std::vector<Face> cap = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}};
    return extrude(outline, depth, cap);
}

TriMesh plateWithHole(double side, double thickness, double hole) {
    // A square frame: outer square minus the centred square hole, as four boxes' worth of
    // quads sharing the vertices of an 4 x 4 grid of x/y coordinates.
    TriMesh m;
    const double a = side / 2, b = hole / 2, h = thickness / 2;
    const double xs[4] = {-a, -b, b, a};
    auto vid = [&](int i, int j, int k) { return (k * 4 + j) * 4 + i; };
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i)
                addVertex(m, Vec3(xs[i], xs[j], k ? h : -h));
    auto solid = [](int i, int j) { return !(i == 1 && j == 1); };
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            if (!solid(i, j))
                continue;
            // top (+z) and bottom (-z) of cell (i, j)
            m.faces.push_back({vid(i, j, 1), vid(i + 1, j, 1), vid(i + 1, j + 1, 1)});
            m.faces.push_back({vid(i, j, 1), vid(i + 1, j + 1, 1), vid(i, j + 1, 1)});
            m.faces.push_back({vid(i, j, 0), vid(i + 1, j + 1, 0), vid(i + 1, j, 0)});
            m.faces.push_back({vid(i, j, 0), vid(i, j + 1, 0), vid(i + 1, j + 1, 0)});
        }
    // Side walls: an edge of a solid cell facing a non-solid cell or the outside.
    auto inside = [&](int i, int j) { return i >= 0 && j >= 0 && i < 3 && j < 3 && solid(i, j); };
    auto wall = [&](int i0, int j0, int i1, int j1) {
        // Wall along the grid edge from (i0, j0) to (i1, j1); the solid side is on the left when
        // walking from 0 to 1 seen from +z, so the outward normal points to the right.
        m.faces.push_back({vid(i0, j0, 0), vid(i1, j1, 0), vid(i1, j1, 1)});
        m.faces.push_back({vid(i0, j0, 0), vid(i1, j1, 1), vid(i0, j0, 1)});
    };
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            if (!inside(i, j))
                continue;
            if (!inside(i, j - 1))
                wall(i, j, i + 1, j); // -y side: walk +x, right is -y
            if (!inside(i + 1, j))
                wall(i + 1, j, i + 1, j + 1); // +x side
            if (!inside(i, j + 1))
                wall(i + 1, j + 1, i, j + 1); // +y side
            if (!inside(i - 1, j))
                wall(i, j + 1, i, j); // -x side
        }
    m.updateDerived();
    return m;
}

} // namespace gf::primitives
