// Analytic shapes generated in code (metres), for the demo dataset and for tests with known
// answers. All are closed, outward-oriented and centred at the origin unless stated.
#pragma once

#include "core/mesh/Mesh.h"

namespace gf::primitives {

/// Geodesic sphere from a subdivided icosahedron; 20 * 4^subdivisions triangles.
TriMesh sphere(double radius, int subdivisions = 4);
/// Axis-aligned box with the given edge lengths; each face split into n x n quads (2 tris each).
TriMesh box(double sx, double sy, double sz, int n = 1);
/// Cylinder along z, height h centred at the origin, `segments` around, caps included.
TriMesh cylinder(double radius, double height, int segments = 64, int rings = 1);
/// Torus around z: major radius R, minor radius r.
TriMesh torus(double R, double r, int majorSegments = 64, int minorSegments = 32);
/// Thin plate: a box sx x sy x thickness (z).
TriMesh plate(double sx, double sy, double thickness);
/// L-shaped prism: two legs of the given length and thickness in the xy plane, extruded along z
/// by depth. The corner is at the origin, legs along +x and +y.
TriMesh lShape(double legLength, double thickness, double depth);
/// Square plate (sx x sx x thickness) with a centred square hole of the given side.
TriMesh plateWithHole(double side, double thickness, double hole);

} // namespace gf::primitives
