// Small converters from the core's geometry to VTK data, shared by the 3D scene, the gripper
// drawings and the trial replay. Pure data (no rendering): every function returns a new object.
#pragma once

#include "core/common/Types.h"
#include "core/mesh/Mesh.h"

#include <vtkSmartPointer.h>

#include <array>
#include <utility>
#include <vector>

class vtkActor;
class vtkDoubleArray;
class vtkMatrix4x4;
class vtkPolyData;
class vtkPolyDataMapper;
class vtkUnsignedCharArray;

namespace gf::ui {

/// An actor with a polydata mapper on an empty polydata.
vtkSmartPointer<vtkActor> makeActor();
vtkPolyDataMapper* mapperOf(vtkActor* a);
vtkSmartPointer<vtkMatrix4x4> toVtk(const Eigen::Matrix4d& m);

/// The triangles of `m` (points and cells copied in bulk).
vtkSmartPointer<vtkPolyData> meshPolyData(const TriMesh& m);
/// Points joined pairwise by line cells, one cell per pair.
vtkSmartPointer<vtkPolyData> segments(const std::vector<std::pair<Vec3, Vec3>>& segs);
/// One vertex cell per point.
vtkSmartPointer<vtkPolyData> pointCloud(const std::vector<Vec3>& p);
vtkSmartPointer<vtkDoubleArray> scalars(const std::vector<double>& v, const char* name);
/// [min, max] of the finite values, widened when degenerate.
std::pair<double, double> finiteRange(const std::vector<double>& v);

/// A circle (polyline) or disk (polygon) of `sides` sides.
vtkSmartPointer<vtkPolyData> regularPolygon(const Vec3& center, const Vec3& normal, double radius,
                                            int sides, bool filled);
/// A tube along the polyline `pts` whose radius varies linearly between `radii`, closed at its
/// ends when `capped`.
vtkSmartPointer<vtkPolyData> tube(const std::vector<Vec3>& pts, const std::vector<double>& radii,
                                  int sides, bool capped);
/// A triangular prism: the triangle `c` and its copy shifted by `d`, closed by three quads.
vtkSmartPointer<vtkPolyData> prism(const std::array<Vec3, 3>& c, const Vec3& d);
/// An axis-aligned box of `size` centred at the origin.
vtkSmartPointer<vtkPolyData> box(const Vec3& size);
/// RGB per entry: green for true, red for false.
vtkSmartPointer<vtkUnsignedCharArray> hitColors(const std::vector<bool>& ok);

} // namespace gf::ui
