// Mesh analysis and orientation of the prepare stage (docs/DESIGN.md 3.1): edge topology
// (components, boundary and non-manifold edges, closed shells) and the orientation pass that
// makes closed shells face outward.
#include "core/mesh/Mesh.h"
#include "internal/MeshInternal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace gf::detail {

namespace {

int findRoot(std::vector<int>& parent, int x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

} // namespace

Topology analyseTopology(const std::vector<Face>& faces, std::size_t nVertices) {
    Topology t;
    t.edges.reserve(faces.size() * 3);
    for (std::size_t f = 0; f < faces.size(); ++f) {
        for (int e = 0; e < 3; ++e) {
            const auto a = static_cast<std::uint32_t>(faces[f][e]);
            const auto b = static_cast<std::uint32_t>(faces[f][(e + 1) % 3]);
            const std::uint64_t key =
                (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
            t.edges.push_back({key, static_cast<int>(f), e});
        }
    }
    std::sort(t.edges.begin(), t.edges.end(), [](const EdgeRec& x, const EdgeRec& y) {
        return x.key != y.key     ? x.key < y.key
               : x.face != y.face ? x.face < y.face
                                  : x.local < y.local;
    });

    std::vector<int> parent(faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    t.vertexOnBorder.assign(nVertices, 0);
    std::vector<char> faceOnBorder(faces.size(), 0);
    for (std::size_t i = 0; i < t.edges.size();) {
        std::size_t j = i + 1;
        while (j < t.edges.size() && t.edges[j].key == t.edges[i].key) {
            ++j;
        }
        t.groupStart.push_back(i);
        const std::size_t n = j - i;
        if (n == 1 || n > 2) {
            (n == 1 ? t.boundaryEdges : t.nonManifoldEdges) += 1;
            t.vertexOnBorder[static_cast<std::size_t>(t.edges[i].key >> 32)] = 1;
            t.vertexOnBorder[static_cast<std::size_t>(t.edges[i].key & 0xffffffffu)] = 1;
            for (std::size_t k = i; k < j; ++k) {
                faceOnBorder[t.edges[k].face] = 1;
            }
        }
        for (std::size_t k = i + 1; k < j; ++k) {
            const int ra = findRoot(parent, t.edges[i].face);
            const int rb = findRoot(parent, t.edges[k].face);
            if (ra != rb) {
                parent[std::max(ra, rb)] = std::min(ra, rb);
            }
        }
        i = j;
    }
    t.groupStart.push_back(t.edges.size());

    // Components numbered in order of their first face (deterministic).
    t.component.assign(faces.size(), -1);
    std::vector<int> rootLabel(faces.size(), -1);
    for (std::size_t f = 0; f < faces.size(); ++f) {
        const int r = findRoot(parent, static_cast<int>(f));
        if (rootLabel[r] < 0) {
            rootLabel[r] = t.components++;
        }
        t.component[f] = rootLabel[r];
    }
    t.componentClosed.assign(static_cast<std::size_t>(t.components), 1);
    for (std::size_t f = 0; f < faces.size(); ++f) {
        if (faceOnBorder[f]) {
            t.componentClosed[t.component[f]] = 0;
        }
    }
    return t;
}

namespace {

/// Number of crossings of the ray p + t d (t > 0) with the given faces (Moller-Trumbore).
/// Used only for the nesting parity of closed shells.
int rayCrossings(const std::vector<Vec3>& v, const std::vector<Face>& faces,
                 const std::vector<int>& subset, const Vec3& p, const Vec3& d) {
    int hits = 0;
    for (int f : subset) {
        const Vec3& a = v[faces[f][0]];
        const Vec3 e1 = v[faces[f][1]] - a, e2 = v[faces[f][2]] - a;
        const Vec3 pv = d.cross(e2);
        const double det = e1.dot(pv);
        if (std::abs(det) < 1e-300) {
            continue;
        }
        const double inv = 1.0 / det;
        const Vec3 tv = p - a;
        const double u = tv.dot(pv) * inv;
        if (u < 0 || u > 1) {
            continue;
        }
        const Vec3 qv = tv.cross(e1);
        const double w = d.dot(qv) * inv;
        if (w < 0 || u + w > 1) {
            continue;
        }
        if (e2.dot(qv) * inv > 0) {
            ++hits;
        }
    }
    return hits;
}

} // namespace

/// Orientation pass. Makes every manifold patch consistently oriented (keeping the majority
/// orientation of its faces), then flips whole components so that closed shells enclose their
/// volume (outermost shells outward, cavities inward by nesting parity) and open components
/// face away from their own surface centroid (a heuristic: right for cups and boxes with a
/// missing face, arbitrary for flat sheets). Returns true when any face was flipped.
bool orientFaces(const std::vector<Vec3>& v, std::vector<Face>& faces, const Topology& t,
                 std::vector<std::string>& warnings, const std::string& name) {
    const std::size_t nf = faces.size();
    // Face adjacency across manifold edges, with "same winding" flags.
    std::vector<std::array<int, 3>> nb(nf, {-1, -1, -1});
    std::vector<std::array<char, 3>> sameDir(nf, {0, 0, 0});
    for (std::size_t g = 0; g + 1 < t.groupStart.size(); ++g) {
        const std::size_t i = t.groupStart[g], j = t.groupStart[g + 1];
        if (j - i != 2) {
            continue;
        }
        const EdgeRec& x = t.edges[i];
        const EdgeRec& y = t.edges[i + 1];
        // Consistent neighbours traverse the shared edge in opposite directions.
        const bool same = faces[x.face][x.local] == faces[y.face][y.local];
        nb[x.face][x.local] = y.face;
        nb[y.face][y.local] = x.face;
        sameDir[x.face][x.local] = same;
        sameDir[y.face][y.local] = same;
    }
    std::vector<char> flip(nf, 0), visited(nf, 0);
    std::vector<int> patch, queue;
    bool nonOrientable = false;
    for (std::size_t seed = 0; seed < nf; ++seed) {
        if (visited[seed]) {
            continue;
        }
        patch.clear();
        queue.assign(1, static_cast<int>(seed));
        visited[seed] = 1;
        bool conflict = false;
        for (std::size_t qi = 0; qi < queue.size(); ++qi) {
            const int f = queue[qi];
            patch.push_back(f);
            for (int e = 0; e < 3; ++e) {
                const int g = nb[f][e];
                if (g < 0) {
                    continue;
                }
                const char want = static_cast<char>(flip[f] ^ sameDir[f][e]);
                if (!visited[g]) {
                    visited[g] = 1;
                    flip[g] = want;
                    queue.push_back(g);
                } else if (flip[g] != want) {
                    conflict = true;
                }
            }
        }
        std::size_t flipped = 0;
        for (int f : patch) {
            flipped += flip[f];
        }
        if (conflict) {
            nonOrientable = true; // Moebius-like: no consistent orientation exists, keep input
            for (int f : patch) {
                flip[f] = 0;
            }
        } else if (2 * flipped > patch.size()) {
            for (int f : patch) {
                flip[f] ^= 1;
            }
        }
    }
    if (nonOrientable) {
        warnings.push_back(name + ": the surface is not orientable (Moebius-like patch); "
                                  "face orientation left as loaded");
    }
    for (std::size_t f = 0; f < nf; ++f) {
        if (flip[f]) {
            std::swap(faces[f][1], faces[f][2]);
        }
    }

    // Per component: the sign its signed volume should have.
    const int nc = t.components;
    std::vector<Vec3> centroid(nc, Vec3::Zero());
    std::vector<double> carea(nc, 0.0);
    std::vector<int> firstVertex(nc, -1);
    for (std::size_t f = 0; f < nf; ++f) {
        const int c = t.component[f];
        const Vec3& a = v[faces[f][0]];
        const double ar = 0.5 * (v[faces[f][1]] - a).cross(v[faces[f][2]] - a).norm();
        centroid[c] += ar * (a + v[faces[f][1]] + v[faces[f][2]]) / 3.0;
        carea[c] += ar;
        if (firstVertex[c] < 0) {
            firstVertex[c] = faces[f][0];
        }
    }
    // Nesting parity of closed shells (a cavity inside a shell must face inward). Quadratic in
    // the number of components, so only done for a moderate count.
    constexpr int kMaxNestingComponents = 32;
    // Three generic directions (no axis or diagonal ties); majority vote on the parity makes a
    // ray grazing an edge of the other shell harmless.
    const std::array<Vec3, 3> dirs = {Vec3(0.5773, 0.5871, 0.5671).normalized(),
                                      Vec3(-0.3122, 0.8127, -0.4919).normalized(),
                                      Vec3(0.7013, -0.2231, -0.6771).normalized()};
    std::vector<std::vector<int>> compFaces;
    if (nc > 1 && nc <= kMaxNestingComponents) {
        compFaces.resize(nc);
        for (std::size_t f = 0; f < nf; ++f) {
            compFaces[t.component[f]].push_back(static_cast<int>(f));
        }
    }
    for (int c = 0; c < nc; ++c) {
        if (carea[c] > 0) {
            centroid[c] /= carea[c];
        }
    }
    // Signed volume of every component about its own surface centroid (divergence theorem;
    // independent of the reference point for closed shells, and a fair "which side" measure
    // for open ones).
    std::vector<double> cvol(nc, 0.0);
    for (std::size_t f = 0; f < nf; ++f) {
        const int c = t.component[f];
        const Vec3 a = v[faces[f][0]] - centroid[c], b = v[faces[f][1]] - centroid[c],
                   d = v[faces[f][2]] - centroid[c];
        cvol[c] += a.dot(b.cross(d)) / 6.0;
    }
    // flipComp: 1 flip, 0 keep, -1 undecided (sheet-like open component).
    std::vector<int> flipComp(nc, 0);
    double flippedArea = 0, keptArea = 0;
    for (int c = 0; c < nc; ++c) {
        if (carea[c] <= 0) {
            continue;
        }
        int wantSign = 1;
        if (t.componentClosed[c] && nc > 1 && nc <= kMaxNestingComponents) {
            int depth = 0;
            for (int o = 0; o < nc; ++o) {
                if (o == c || !t.componentClosed[o]) {
                    continue;
                }
                int votes = 0;
                for (const Vec3& d : dirs) {
                    votes += rayCrossings(v, faces, compFaces[o], v[firstVertex[c]], d) % 2;
                }
                if (votes >= 2) {
                    ++depth;
                }
            }
            wantSign = depth % 2 == 0 ? 1 : -1;
        }
        const double vol = cvol[c];
        // Open components: the enclosed-volume sign is only meaningful when clear (a cup, a box
        // with a missing side); for sheet-like patches (|V| ~ 0 relative to A^1.5) it is noise.
        const bool decisive =
            t.componentClosed[c] || std::abs(vol) > 0.01 * std::pow(carea[c], 1.5);
        if (!decisive) {
            flipComp[c] = -1;
            continue;
        }
        flipComp[c] = vol * wantSign < 0 ? 1 : 0;
        (flipComp[c] ? flippedArea : keptArea) += carea[c];
    }
    // Undecided sheets follow the file's winding convention as seen on the decisive components
    // (e.g. an exporter that writes every face clockwise).
    const int sheetFlip = flippedArea > keptArea ? 1 : 0;
    for (std::size_t f = 0; f < nf; ++f) {
        const int c = t.component[f];
        if (flipComp[c] == 1 || (flipComp[c] == -1 && sheetFlip == 1)) {
            std::swap(faces[f][1], faces[f][2]);
            flip[f] ^= 1;
        }
    }
    bool any = false;
    for (std::size_t f = 0; f < nf; ++f) {
        any = any || flip[f];
    }
    return any;
}

} // namespace gf::detail
