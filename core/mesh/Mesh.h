// Triangle meshes and the per-object report of the prepare stage (docs/DESIGN.md 3.1).
#pragma once

#include "core/common/Task.h"
#include "core/common/Types.h"

#include <filesystem>
#include <string>
#include <vector>

namespace gf {

/// An indexed triangle mesh in metres. Derived arrays (normals, areas) are filled by
/// updateDerived(); every stage after prepare may rely on them.
struct TriMesh {
    std::vector<Vec3> vertices;
    std::vector<Face> faces;
    std::vector<Vec3> faceNormals; ///< unit; zero for degenerate faces
    std::vector<double> faceAreas;

    void updateDerived();
    Vec3 bboxMin() const;
    Vec3 bboxMax() const;
    double bboxDiagonal() const;
    double area() const;
};

/// What the prepare stage found out about an object; exported in dataset.json.
struct MeshReport {
    int triangles = 0;
    int vertices = 0;
    int components = 0;
    bool closed = false;       ///< watertight: every edge shared by exactly two faces
    int nonManifoldEdges = 0;  ///< edges shared by more than two faces
    int boundaryEdges = 0;     ///< edges with one face
    int selfIntersections = 0; ///< pairs of intersecting faces (estimated when sampled)
    /// 0: selfIntersections is the exact count; else the fraction of the faces whose pairs were
    /// tested (meshes above detail::kSelfIntersectionExactFaces faces) and the count an estimate
    double selfIntersectionsSampled = 0;
    int removedDegenerate = 0; ///< degenerate faces dropped on load
    int removedDuplicate = 0;  ///< duplicate faces dropped on load
    int weldedVertices = 0;    ///< duplicate vertices merged
    bool reoriented = false;   ///< faces flipped to point outward
    double surfaceArea = 0;    ///< m^2
    double volume = 0;         ///< m^3, closed meshes only (0 otherwise)
    Vec3 bboxMin = Vec3::Zero(), bboxMax = Vec3::Zero();
    double bboxDiagonal = 0;
    std::vector<std::string> warnings; ///< e.g. scale warnings
};

/// Mass properties for uniform density (docs/DESIGN.md 3.1).
struct MassProperties {
    Vec3 com = Vec3::Zero();
    /// "volume" (closed mesh, divergence theorem) or "surface" (area-weighted centroid).
    std::string comMethod = "surface";
    double mass = 0;                 ///< kg
    Mat3 inertia = Mat3::Identity(); ///< kg m^2 about the centre of mass, object axes
    double characteristicLength = 0; ///< max distance from com to a vertex (torque scaling)
};

/// An object after the prepare stage: everything later stages need.
struct PreparedMesh {
    TriMesh mesh;
    MeshReport report;
    MassProperties mass;
    std::vector<Vec3> vertexNormals;             ///< area-weighted, unit
    std::vector<double> vertexMeanCurvature;     ///< H (1/m), signed, per vertex
    std::vector<double> vertexGaussianCurvature; ///< K (1/m^2), per vertex
};

/// Limits of one mesh load (mesh.load_timeout, mesh.load_memory). Files read by assimp are parsed
/// in a separate loader process that is killed when it exceeds them; the native parsers (OBJ, STL,
/// PLY, OFF) run in the calling process and refuse files whose size needs more memory than this.
struct LoadOptions {
    double timeoutSeconds = 30.0;
    double memoryBytes = 4.0 * 1024 * 1024 * 1024;
};

/// Load a mesh file: merge every mesh of the scene with node transforms applied, triangulate.
/// OBJ, STL, PLY and OFF are read by native parsers that give exactly what assimp gives; other
/// formats (and files the native parsers leave alone) are read by assimp in an isolated loader
/// process, so a crash, endless loop or runaway allocation in assimp becomes this file's
/// MeshError. Throws MeshError ("<file>: <what>") for unreadable files, empty scenes, no
/// triangles, NaN/Inf coordinates or a loader that crashed or hit a limit; throws Cancelled when
/// `task` is cancelled while loading (the loader process is killed at once).
TriMesh loadMesh(const std::filesystem::path& file, const LoadOptions& opts,
                 const TaskContext& task = noTask());
/// loadMesh with the default limits.
TriMesh loadMesh(const std::filesystem::path& file);

struct PrepareOptions {
    double scale = 1.0;
    bool orient = true;
    double density = 500.0;
};

/// Scale, weld duplicate vertices, drop degenerate and duplicate faces, analyse (components,
/// closedness, non-manifold edges, self-intersections), orient closed meshes outward, compute
/// mass properties and curvature. `name` prefixes errors and warnings. Throws MeshError when
/// nothing usable is left.
PreparedMesh prepareMesh(TriMesh raw, const PrepareOptions& opts, const std::string& name);

/// Torque scaling length of an object's wrenches (Ferrari-Canny epsilon, robust force closure):
/// mesh.mass.characteristicLength, or half the bounding-box diagonal when that is not set.
double torqueLength(const PreparedMesh& mesh);

/// The absolute principal curvature sum |k1|+|k2| from H and K.
inline double totalCurvature(double H, double K) {
    const double disc = H * H - K;
    return K >= 0 ? 2.0 * std::abs(H) : 2.0 * std::sqrt(std::max(0.0, disc));
}

} // namespace gf
