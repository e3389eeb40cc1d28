#include "ui/VtkGeometry.h"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkCubeSource.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkRegularPolygonSource.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gf::ui {

vtkSmartPointer<vtkActor> makeActor() {
    auto a = vtkSmartPointer<vtkActor>::New();
    auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
    m->SetInputData(vtkSmartPointer<vtkPolyData>::New());
    a->SetMapper(m);
    return a;
}

vtkPolyDataMapper* mapperOf(vtkActor* a) {
    return vtkPolyDataMapper::SafeDownCast(a->GetMapper());
}

vtkSmartPointer<vtkMatrix4x4> toVtk(const Eigen::Matrix4d& m) {
    auto v = vtkSmartPointer<vtkMatrix4x4>::New();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            v->SetElement(r, c, m(r, c));
    return v;
}

vtkSmartPointer<vtkPolyData> meshPolyData(const TriMesh& m) {
    // Bulk copies into the arrays VTK keeps (offsets + connectivity): a 75k-triangle scan
    // converts in about a millisecond, against tens with InsertNextCell per face.
    auto coords = vtkSmartPointer<vtkDoubleArray>::New();
    coords->SetNumberOfComponents(3);
    coords->SetNumberOfTuples(vtkIdType(m.vertices.size()));
    double* c = coords->GetPointer(0);
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
        std::copy(m.vertices[i].data(), m.vertices[i].data() + 3, c + 3 * i);
    auto pts = vtkSmartPointer<vtkPoints>::New();
    pts->SetData(coords);
    auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
    offsets->SetNumberOfValues(vtkIdType(m.faces.size() + 1));
    auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
    conn->SetNumberOfValues(vtkIdType(3 * m.faces.size()));
    vtkIdType* o = offsets->GetPointer(0);
    vtkIdType* k = conn->GetPointer(0);
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        o[f] = vtkIdType(3 * f);
        for (int j = 0; j < 3; ++j)
            k[3 * f + std::size_t(j)] = m.faces[f][std::size_t(j)];
    }
    o[m.faces.size()] = vtkIdType(3 * m.faces.size());
    auto polys = vtkSmartPointer<vtkCellArray>::New();
    polys->SetData(offsets, conn);
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(pts);
    pd->SetPolys(polys);
    return pd;
}

vtkSmartPointer<vtkPolyData> segments(const std::vector<std::pair<Vec3, Vec3>>& segs) {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(vtkIdType(2 * segs.size()));
    auto lines = vtkSmartPointer<vtkCellArray>::New();
    lines->AllocateExact(vtkIdType(segs.size()), vtkIdType(2 * segs.size()));
    for (std::size_t i = 0; i < segs.size(); ++i) {
        pts->SetPoint(vtkIdType(2 * i), segs[i].first.data());
        pts->SetPoint(vtkIdType(2 * i + 1), segs[i].second.data());
        const vtkIdType ids[2] = {vtkIdType(2 * i), vtkIdType(2 * i + 1)};
        lines->InsertNextCell(2, ids);
    }
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(pts);
    pd->SetLines(lines);
    return pd;
}

vtkSmartPointer<vtkPolyData> pointCloud(const std::vector<Vec3>& p) {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(vtkIdType(p.size()));
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    verts->AllocateExact(vtkIdType(p.size()), vtkIdType(p.size()));
    for (std::size_t i = 0; i < p.size(); ++i) {
        pts->SetPoint(vtkIdType(i), p[i].data());
        const vtkIdType id = vtkIdType(i);
        verts->InsertNextCell(1, &id);
    }
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(pts);
    pd->SetVerts(verts);
    return pd;
}

vtkSmartPointer<vtkDoubleArray> scalars(const std::vector<double>& v, const char* name) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(name);
    a->SetNumberOfValues(vtkIdType(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i)
        a->SetValue(vtkIdType(i), v[i]);
    return a;
}

std::pair<double, double> finiteRange(const std::vector<double>& v) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double x : v)
        if (std::isfinite(x)) {
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
    if (!std::isfinite(lo))
        return {0.0, 1.0};
    if (hi - lo < 1e-12) {
        const double pad = std::max(1e-6, 0.05 * std::abs(hi));
        lo -= pad;
        hi += pad;
    }
    return {lo, hi};
}

vtkSmartPointer<vtkPolyData> regularPolygon(const Vec3& center, const Vec3& normal, double radius,
                                            int sides, bool filled) {
    auto src = vtkSmartPointer<vtkRegularPolygonSource>::New();
    src->SetCenter(center.data());
    src->SetNormal(normal.data());
    src->SetRadius(radius);
    src->SetNumberOfSides(sides);
    src->SetGeneratePolygon(filled);
    src->SetGeneratePolyline(!filled);
    src->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
    src->Update();
    return src->GetOutput();
}

vtkSmartPointer<vtkPolyData> tube(const std::vector<Vec3>& pts, const std::vector<double>& radii,
                                  int sides, bool capped) {
    auto line = vtkSmartPointer<vtkPolyData>::New();
    auto p = vtkSmartPointer<vtkPoints>::New();
    p->SetDataTypeToDouble();
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    cells->InsertNextCell(vtkIdType(pts.size()));
    for (const Vec3& x : pts)
        cells->InsertCellPoint(p->InsertNextPoint(x.data()));
    line->SetPoints(p);
    line->SetLines(cells);
    line->GetPointData()->SetScalars(scalars(radii, "radius"));
    auto f = vtkSmartPointer<vtkTubeFilter>::New();
    f->SetInputData(line);
    f->SetVaryRadiusToVaryRadiusByAbsoluteScalar();
    f->SetNumberOfSides(sides);
    f->SetCapping(capped);
    f->Update();
    vtkSmartPointer<vtkPolyData> out = f->GetOutput();
    out->GetPointData()->SetScalars(nullptr); // the radii are no colours
    return out;
}

vtkSmartPointer<vtkPolyData> prism(const std::array<Vec3, 3>& c, const Vec3& d) {
    auto p = vtkSmartPointer<vtkPoints>::New();
    p->SetDataTypeToDouble();
    for (const Vec3& x : c)
        p->InsertNextPoint(x.data());
    for (const Vec3& x : c)
        p->InsertNextPoint(Vec3(x + d).data());
    auto polys = vtkSmartPointer<vtkCellArray>::New();
    const vtkIdType front[3] = {0, 1, 2}, back[3] = {5, 4, 3};
    polys->InsertNextCell(3, front);
    polys->InsertNextCell(3, back);
    for (vtkIdType k = 0; k < 3; ++k) {
        const vtkIdType q[4] = {k, k + 3, (k + 1) % 3 + 3, (k + 1) % 3};
        polys->InsertNextCell(4, q);
    }
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    pd->SetPoints(p);
    pd->SetPolys(polys);
    return pd;
}

vtkSmartPointer<vtkPolyData> box(const Vec3& size) {
    auto cube = vtkSmartPointer<vtkCubeSource>::New();
    cube->SetXLength(size.x());
    cube->SetYLength(size.y());
    cube->SetZLength(size.z());
    cube->Update();
    return cube->GetOutput();
}

vtkSmartPointer<vtkUnsignedCharArray> hitColors(const std::vector<bool>& ok) {
    auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
    a->SetName("hit");
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(vtkIdType(ok.size()));
    for (std::size_t i = 0; i < ok.size(); ++i) {
        const unsigned char hit[3] = {40, 220, 70}, miss[3] = {240, 40, 30};
        a->SetTypedTuple(vtkIdType(i), ok[i] ? hit : miss);
    }
    return a;
}

} // namespace gf::ui
