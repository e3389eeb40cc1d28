#include "ui/Scene3D.h"

#include "core/common/Error.h"
#include "core/grippers/ThreeFingerGripper.h"
#include "core/metrics/Metric.h"
#include "ui/VtkView.h"

#include <vtkActor.h>
#include <vtkArrowSource.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellPicker.h>
#include <vtkCoordinate.h>
#include <vtkCubeSource.h>
#include <vtkCylinderSource.h>
#include <vtkDoubleArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLegendBoxActor.h>
#include <vtkLookupTable.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

namespace gf::ui {

namespace {

/// The mesh colour (tests look for it in the framebuffer).
constexpr double kMeshColor[3] = {0.86, 0.62, 0.30};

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

/// Points joined pairwise by line cells, one cell per pair.
vtkSmartPointer<vtkPolyData> segments(const std::vector<std::pair<Vec3, Vec3>>& segs) {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(vtkIdType(2 * segs.size()));
    auto lines = vtkSmartPointer<vtkCellArray>::New();
    for (std::size_t i = 0; i < segs.size(); ++i) {
        pts->SetPoint(vtkIdType(2 * i), segs[i].first.data());
        pts->SetPoint(vtkIdType(2 * i + 1), segs[i].second.data());
        lines->InsertNextCell(2);
        lines->InsertCellPoint(vtkIdType(2 * i));
        lines->InsertCellPoint(vtkIdType(2 * i + 1));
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
    for (std::size_t i = 0; i < p.size(); ++i) {
        pts->SetPoint(vtkIdType(i), p[i].data());
        verts->InsertNextCell(1);
        verts->InsertCellPoint(vtkIdType(i));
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

/// [min, max] of the finite values, widened when degenerate.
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

/// The grippers' colour (jaws, cup, fingers).
constexpr double kGripperColor[3] = {0.40, 0.52, 0.78};

/// A circle (polyline) or disk (polygon) of `sides` sides.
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

/// A tube along the polyline `pts` whose radius varies linearly between `radii`, closed at its
/// ends when `capped`.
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

/// A triangular prism: the triangle `c` and its copy shifted by `d`, closed by three quads.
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

/// RGB per ring ray: green for a hit, red for a miss.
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

/// Distinct colours for the funnel's filters (rejected pairs).
const double kFilterColors[][3] = {{0.89, 0.10, 0.11}, {0.22, 0.49, 0.72}, {0.30, 0.69, 0.29},
                                   {0.60, 0.31, 0.64}, {1.00, 0.50, 0.00}, {0.65, 0.34, 0.16},
                                   {0.97, 0.51, 0.75}, {0.60, 0.60, 0.60}};

} // namespace

double candidateValue(const GraspCandidate& c, const std::string& metric) {
    if (metric.empty() || metric == "width")
        return c.width;
    auto it = c.metrics.find(metric);
    return it == c.metrics.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

Scene3D::Scene3D(VtkView* view, QObject* parent) : QObject(parent), view_(view) {
    vtkRenderer* ren = view_->renderer();
    mesh_ = makeActor();
    mesh_->GetProperty()->SetColor(kMeshColor[0], kMeshColor[1], kMeshColor[2]);
    mesh_->GetProperty()->SetSpecular(0.2);
    mesh_->GetProperty()->SetSpecularPower(20);
    mesh_->GetProperty()->SetAmbient(0.15);
    mesh_->PickableOff();
    samplesActor_ = makeActor();
    samplesActor_->GetProperty()->SetColor(0.15, 0.35, 0.85);
    samplesActor_->GetProperty()->SetPointSize(4);
    samplesActor_->GetProperty()->RenderPointsAsSpheresOn();
    samplesActor_->PickableOff();
    lines_ = makeActor();
    lines_->GetProperty()->SetLineWidth(2);
    contacts_ = makeActor();
    contacts_->GetProperty()->SetPointSize(7);
    contacts_->GetProperty()->RenderPointsAsSpheresOn();
    contacts_->PickableOff();
    rejected_ = makeActor();
    rejected_->GetProperty()->SetLineWidth(1);
    rejected_->GetProperty()->SetPointSize(7); // rejected samples, over the sample points
    rejected_->GetProperty()->RenderPointsAsSpheresOn();
    rejected_->GetProperty()->SetOpacity(0.5);
    rejected_->PickableOff();
    highlight_ = makeActor();
    highlight_->GetProperty()->SetColor(1.0, 0.95, 0.1);
    highlight_->GetProperty()->SetLineWidth(6);
    highlight_->GetProperty()->SetPointSize(14);
    highlight_->GetProperty()->RenderPointsAsSpheresOn();
    highlight_->GetProperty()->RenderLinesAsTubesOn();
    highlight_->PickableOff();
    cloud_ = makeActor();
    cloud_->GetProperty()->SetColor(0.2, 0.9, 0.9);
    cloud_->GetProperty()->SetPointSize(2);
    cloud_->PickableOff();
    cloud_->VisibilityOff();

    metricLut_ = vtkSmartPointer<vtkLookupTable>::New();
    metricLut_->SetHueRange(0.0, 0.33); // red (low) to green (high)
    metricLut_->SetNanColor(0.6, 0.6, 0.6, 1.0);
    metricLut_->Build();
    curvatureLut_ = vtkSmartPointer<vtkLookupTable>::New();
    curvatureLut_->SetHueRange(0.667, 0.0);
    curvatureLut_->Build();
    filterLut_ = vtkSmartPointer<vtkLookupTable>::New();

    for (auto* m : {mapperOf(lines_), mapperOf(contacts_)}) {
        m->SetLookupTable(metricLut_);
        m->UseLookupTableScalarRangeOn();
    }
    mapperOf(lines_)->SetScalarModeToUseCellData();
    mapperOf(contacts_)->SetScalarModeToUsePointData();
    mapperOf(samplesActor_)->SetLookupTable(curvatureLut_);
    mapperOf(samplesActor_)->UseLookupTableScalarRangeOn();
    mapperOf(rejected_)->SetLookupTable(filterLut_);
    mapperOf(rejected_)->UseLookupTableScalarRangeOn();
    mapperOf(rejected_)->SetScalarModeToUseCellData();

    scalarBar_ = vtkSmartPointer<vtkScalarBarActor>::New();
    scalarBar_->SetLookupTable(metricLut_);
    scalarBar_->SetNumberOfLabels(5);
    scalarBar_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    scalarBar_->SetPosition(0.90, 0.08);
    scalarBar_->SetWidth(0.08);
    scalarBar_->SetHeight(0.55);
    scalarBar_->SetLabelFormat("%.3g");
    scalarBar_->GetTitleTextProperty()->SetFontSize(12);
    scalarBar_->GetLabelTextProperty()->SetFontSize(11);
    scalarBar_->UnconstrainedFontSizeOn();
    scalarBar_->VisibilityOff();

    legend_ = vtkSmartPointer<vtkLegendBoxActor>::New();
    legend_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    legend_->SetPosition(0.01, 0.70);
    legend_->SetWidth(0.28);
    legend_->SetHeight(0.28);
    legend_->UseBackgroundOn();
    legend_->SetBackgroundColor(0.1, 0.1, 0.1);
    legend_->SetBackgroundOpacity(0.6);
    legend_->VisibilityOff();

    picker_ = vtkSmartPointer<vtkCellPicker>::New();
    picker_->SetTolerance(0.006);
    picker_->PickFromListOn();
    picker_->AddPickList(lines_);

    for (vtkProp* p : std::initializer_list<vtkProp*>{mesh_, samplesActor_, rejected_, lines_,
                                                      contacts_, highlight_, cloud_})
        ren->AddActor(p);
    ren->AddActor2D(scalarBar_);
    ren->AddActor2D(legend_);
}

Scene3D::~Scene3D() = default;

void Scene3D::render() {
    view_->update();
}

void Scene3D::setObject(std::shared_ptr<const PreparedObject> prepared,
                        std::shared_ptr<const SampleSet> samples,
                        std::shared_ptr<const SelectionResult> selection, const Config& cfg) {
    cfg_ = cfg;
    const bool newMesh = prepared.get() != lastMesh_;
    prepared_ = std::move(prepared);
    samples_ = std::move(samples);
    if (selection != selection_)
        selected_ = -1;
    selection_ = std::move(selection);
    if (newMesh) {
        lastMesh_ = prepared_.get();
        auto pd = vtkSmartPointer<vtkPolyData>::New();
        if (prepared_) {
            const TriMesh& m = prepared_->mesh.mesh;
            auto pts = vtkSmartPointer<vtkPoints>::New();
            pts->SetDataTypeToDouble();
            pts->SetNumberOfPoints(vtkIdType(m.vertices.size()));
            for (std::size_t i = 0; i < m.vertices.size(); ++i)
                pts->SetPoint(vtkIdType(i), m.vertices[i].data());
            auto polys = vtkSmartPointer<vtkCellArray>::New();
            polys->AllocateEstimate(vtkIdType(m.faces.size()), 3);
            for (const Face& f : m.faces) {
                const vtkIdType ids[3] = {f[0], f[1], f[2]};
                polys->InsertNextCell(3, ids);
            }
            pd->SetPoints(pts);
            pd->SetPolys(polys);
        }
        mapperOf(mesh_)->SetInputData(pd);
    }
    rebuildSamples();
    rebuildCandidates();
    rebuildRejected();
    rebuildGripper();
    if (newMesh)
        resetCamera();
    render();
}

void Scene3D::showTrialFrame(const TrialFrame& frame, const std::string& gripper, double fingerSize,
                             double cupRadius, const Vec3& gravity) {
    vtkRenderer* ren = view_->renderer();
    const Gripper* g = findGripper(gripper);
    const bool suction = g && g->contactModel().kind == ContactKind::Suction;
    if (!replaying_) {
        replaying_ = true;
        hiddenForReplay_.clear();
        for (vtkActor* a : std::initializer_list<vtkActor*>{samplesActor_, rejected_, lines_,
                                                            contacts_, highlight_, cloud_}) {
            hiddenForReplay_.push_back({a, a->GetVisibility() != 0});
            a->VisibilityOff();
        }
        for (auto& [role, a] : gripper_)
            a->VisibilityOff();
        for (auto& f : frustums_)
            f->VisibilityOff();
    }
    if (trialFingers_.size() != frame.fingers.size()) {
        for (auto& a : trialFingers_)
            ren->RemoveActor(a);
        trialFingers_.clear();
        for (std::size_t i = 0; i < frame.fingers.size(); ++i) {
            auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
            if (suction) {
                // The cup: a disk of the lip's radius behind the contact, along the frame's x.
                auto cyl = vtkSmartPointer<vtkCylinderSource>::New();
                cyl->SetRadius(cupRadius);
                cyl->SetHeight(0.3 * cupRadius);
                cyl->SetResolution(32);
                cyl->Update();
                // vtkCylinderSource runs along y; turn it onto x and put it behind the contact.
                auto pd = vtkSmartPointer<vtkPolyData>::New();
                pd->DeepCopy(cyl->GetOutput());
                vtkPoints* pts = pd->GetPoints();
                for (vtkIdType k = 0; k < pts->GetNumberOfPoints(); ++k) {
                    double q[3];
                    pts->GetPoint(k, q);
                    pts->SetPoint(k, q[1] - 0.15 * cupRadius, q[0], q[2]);
                }
                m->SetInputData(pd);
            } else {
                auto cube = vtkSmartPointer<vtkCubeSource>::New();
                cube->SetXLength(fingerSize);
                cube->SetYLength(fingerSize);
                cube->SetZLength(fingerSize);
                cube->Update();
                m->SetInputData(cube->GetOutput());
            }
            auto a = vtkSmartPointer<vtkActor>::New();
            a->SetMapper(m);
            a->PickableOff();
            a->GetProperty()->SetColor(kGripperColor[0], kGripperColor[1], kGripperColor[2]);
            ren->AddActor(a);
            trialFingers_.push_back(a);
        }
    }
    for (std::size_t i = 0; i < frame.fingers.size(); ++i)
        trialFingers_[i]->SetUserMatrix(toVtk(frame.fingers[i].matrix()));
    mesh_->SetUserMatrix(toVtk(frame.object.matrix()));

    if (!gravityArrow_) {
        auto arrow = vtkSmartPointer<vtkArrowSource>::New();
        arrow->SetTipResolution(24);
        arrow->SetShaftResolution(24);
        arrow->Update();
        auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
        m->SetInputData(arrow->GetOutput());
        gravityArrow_ = vtkSmartPointer<vtkActor>::New();
        gravityArrow_->SetMapper(m);
        gravityArrow_->PickableOff();
        gravityArrow_->GetProperty()->SetColor(0.85, 0.15, 0.1);
        ren->AddActor(gravityArrow_);
    }
    gravityArrow_->SetVisibility(frame.gravityOn && gravity.norm() > 0);
    if (prepared_ && gravity.norm() > 0) {
        // vtkArrowSource points along +x from the origin, length 1: scale to half the object.
        const Vec3 lo = prepared_->mesh.mesh.bboxMin(), hi = prepared_->mesh.mesh.bboxMax();
        const double len = 0.5 * (hi - lo).maxCoeff();
        const Vec3 x = gravity.normalized();
        const Vec3 y = anyPerpendicular(x), z = x.cross(y);
        Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
        t.block<3, 1>(0, 0) = x * len;
        t.block<3, 1>(0, 1) = y * len;
        t.block<3, 1>(0, 2) = z * len;
        t.block<3, 1>(0, 3) = frame.object * prepared_->mesh.mass.com;
        gravityArrow_->SetUserMatrix(toVtk(t));
    }
    render();
}

void Scene3D::endTrialReplay() {
    if (!replaying_)
        return;
    replaying_ = false;
    vtkRenderer* ren = view_->renderer();
    for (auto& a : trialFingers_)
        ren->RemoveActor(a);
    trialFingers_.clear();
    if (gravityArrow_)
        gravityArrow_->VisibilityOff();
    mesh_->SetUserMatrix(nullptr);
    for (auto& [a, visible] : hiddenForReplay_)
        a->SetVisibility(visible);
    hiddenForReplay_.clear();
    rebuildSamples();
    rebuildCandidates();
    rebuildRejected();
    rebuildGripper();
    for (auto& f : frustums_)
        f->SetVisibility(showCameras_);
    render();
}

vtkActor* Scene3D::meshActor() const {
    return mesh_;
}

bool Scene3D::gravityArrowVisible() const {
    return gravityArrow_ && gravityArrow_->GetVisibility();
}

void Scene3D::resetCamera() {
    vtkRenderer* ren = view_->renderer();
    if (prepared_) {
        const Vec3 lo = prepared_->mesh.mesh.bboxMin(), hi = prepared_->mesh.mesh.bboxMax();
        double b[6] = {lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z()};
        vtkCamera* cam = ren->GetActiveCamera();
        const Vec3 c = 0.5 * (lo + hi);
        cam->SetFocalPoint(c.x(), c.y(), c.z());
        cam->SetPosition(c.x() + 1.0, c.y() - 1.6, c.z() + 1.1);
        cam->SetViewUp(0, 0, 1);
        ren->ResetCamera(b);
    } else {
        ren->ResetCamera();
    }
    ren->ResetCameraClippingRange();
    render();
}

void Scene3D::rebuildSamples() {
    std::vector<Vec3> p;
    std::vector<double> curv;
    if (samples_)
        for (const auto& s : samples_->samples) {
            p.push_back(s.position);
            curv.push_back(s.curvature);
        }
    auto pd = pointCloud(p);
    if (curvatureColors_ && !curv.empty()) {
        pd->GetPointData()->SetScalars(scalars(curv, "curvature"));
        // Colour range up to the 95th percentile so a few sharp edges do not wash it out.
        std::vector<double> sorted = curv;
        std::sort(sorted.begin(), sorted.end());
        double lo = sorted.front(), hi = sorted[std::size_t(0.95 * double(sorted.size() - 1))];
        if (hi - lo < 1e-9)
            hi = lo + 1.0;
        curvatureLut_->SetTableRange(lo, hi);
        mapperOf(samplesActor_)->ScalarVisibilityOn();
    } else {
        mapperOf(samplesActor_)->ScalarVisibilityOff();
    }
    mapperOf(samplesActor_)->SetInputData(pd);
    samplesActor_->SetVisibility(showSamples_ && !p.empty());
}

void Scene3D::rebuildCandidates() {
    // One pickable line cell per segment: a cup's tick along its axis (one cell), a pair's
    // p1 p2 (one cell), a triple's triangle (three cells); cellCandidate_ maps cells to ids.
    std::vector<std::pair<Vec3, Vec3>> segs;
    std::vector<Vec3> pts;
    std::vector<double> values, cellValues, pointValues;
    cellCandidate_.clear();
    const double tick = tickLength(); // drawn length of a cup's axis tick
    if (selection_)
        for (const auto& c : selection_->candidates) {
            const std::size_t n = c.contacts.size();
            if (n < 1 || n > 3 || (n == 1 && c.normals.empty()))
                continue;
            const double v = candidateValue(c, metric_);
            values.push_back(v);
            if (n == 1)
                segs.emplace_back(c.contacts[0], c.contacts[0] + tick * c.normals[0].normalized());
            else if (n == 2)
                segs.emplace_back(c.contacts[0], c.contacts[1]);
            else
                for (std::size_t k = 0; k < 3; ++k)
                    segs.emplace_back(c.contacts[k], c.contacts[(k + 1) % 3]);
            while (cellCandidate_.size() < segs.size()) {
                cellCandidate_.push_back(c.id);
                cellValues.push_back(v);
            }
            for (std::size_t k = 0; k < n; ++k) {
                pts.push_back(c.contacts[k]);
                pointValues.push_back(v);
            }
        }
    shownCandidates_ = int(values.size());
    auto pd = segments(segs);
    pd->GetCellData()->SetScalars(scalars(cellValues, "metric"));
    mapperOf(lines_)->SetInputData(pd);
    auto cp = pointCloud(pts);
    cp->GetPointData()->SetScalars(scalars(pointValues, "metric"));
    mapperOf(contacts_)->SetInputData(cp);

    const auto [lo, hi] = finiteRange(values);
    bool higherIsBetter = true;
    std::string title = metric_.empty() ? "width" : metric_;
    if (const Metric* m = findMetric(metric_)) {
        higherIsBetter = m->info().higherIsBetter;
        if (!m->info().unit.empty())
            title += " [" + m->info().unit + "]";
    } else if (title == "width") {
        title += " [m]";
    }
    metricLut_->SetHueRange(higherIsBetter ? 0.0 : 0.33, higherIsBetter ? 0.33 : 0.0);
    metricLut_->SetTableRange(lo, hi);
    metricLut_->ForceBuild();
    scalarBar_->SetTitle(title.c_str());
    scalarBar_->SetVisibility(!segs.empty());
    lines_->SetVisibility(!segs.empty());
    contacts_->SetVisibility(!segs.empty());
}

void Scene3D::rebuildRejected() {
    // Pairs (parallel jaw) as lines; grippers that record one sample per rejection (vacuum,
    // three-finger) as points at the sample. Both coloured by the rejecting filter.
    std::vector<std::pair<Vec3, Vec3>> segs;
    std::vector<Vec3> single;
    std::vector<double> segFilter, singleFilter;
    const int nf = selection_ ? int(selection_->funnel.size()) : 0;
    if (showRejected_ && selection_ && samples_) {
        const auto& rej = selection_->rejected;
        const auto& s = samples_->samples;
        auto valid = [&](int i) { return i >= 0 && std::size_t(i) < s.size(); };
        // Deterministic stride subsample: at most kMaxRejected lines.
        const std::size_t stride =
            std::max<std::size_t>(1, (rej.size() + kMaxRejected - 1) / kMaxRejected);
        for (std::size_t i = 0; i < rej.size(); i += stride) {
            const Rejection& r = rej[i];
            if (!valid(r.samples[0]))
                continue;
            const Vec3& p0 = s[std::size_t(r.samples[0])].position;
            if (r.samples[1] < 0) {
                single.push_back(p0);
                singleFilter.push_back(r.filter);
            } else if (valid(r.samples[1])) {
                segs.emplace_back(p0, s[std::size_t(r.samples[1])].position);
                segFilter.push_back(r.filter);
            }
        }
    }
    shownRejected_ = int(segs.size() + single.size());
    // One polydata: the segments' points, then the single samples' points as vertex cells.
    // vtkPolyData orders cells vertices first, then lines: the filter scalars likewise.
    auto pd = segments(segs);
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    for (const Vec3& p : single) {
        verts->InsertNextCell(1);
        verts->InsertCellPoint(pd->GetPoints()->InsertNextPoint(p.data()));
    }
    pd->SetVerts(verts);
    std::vector<double> filter = singleFilter;
    filter.insert(filter.end(), segFilter.begin(), segFilter.end());
    pd->GetCellData()->SetScalars(scalars(filter, "filter"));
    mapperOf(rejected_)->SetInputData(pd);
    const int n = std::max(1, nf);
    filterLut_->SetNumberOfTableValues(n);
    for (int i = 0; i < n; ++i) {
        const double* c = kFilterColors[i % 8];
        filterLut_->SetTableValue(i, c[0], c[1], c[2], 1.0);
    }
    filterLut_->SetTableRange(-0.5, n - 0.5);
    rejected_->SetVisibility(shownRejected_ > 0);

    legend_->SetNumberOfEntries(nf);
    auto square = pointCloud({Vec3(0, 0, 0)});
    for (int i = 0; i < nf; ++i) {
        double c[3] = {kFilterColors[i % 8][0], kFilterColors[i % 8][1], kFilterColors[i % 8][2]};
        legend_->SetEntry(i, square,
                          ("rejected by " + selection_->funnel[std::size_t(i)].name).c_str(), c);
    }
    legend_->SetVisibility(showRejected_ && nf > 0);
}

std::vector<std::string> Scene3D::gripperRoles() const {
    std::vector<std::string> r;
    for (const auto& [role, a] : gripper_)
        r.push_back(role);
    return r;
}

vtkActor* Scene3D::gripperActor(const std::string& role) const {
    for (const auto& [name, a] : gripper_)
        if (name == role)
            return a;
    return nullptr;
}

vtkActor* Scene3D::addBox(const std::string& role, const Vec3& x, const Vec3& y, const Vec3& z,
                          const Vec3& center, const Vec3& size) {
    auto cube = vtkSmartPointer<vtkCubeSource>::New();
    cube->SetXLength(size.x());
    cube->SetYLength(size.y());
    cube->SetZLength(size.z());
    cube->Update();
    vtkActor* a = addGripperActor(role, cube->GetOutput());
    Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
    f.block<3, 1>(0, 0) = x;
    f.block<3, 1>(0, 1) = y;
    f.block<3, 1>(0, 2) = z;
    f.block<3, 1>(0, 3) = center;
    a->SetUserMatrix(toVtk(f));
    a->GetProperty()->SetColor(kGripperColor[0], kGripperColor[1], kGripperColor[2]);
    a->GetProperty()->SetOpacity(0.6);
    return a;
}

vtkActor* Scene3D::addGripperActor(const std::string& role, vtkPolyData* pd) {
    auto a = vtkSmartPointer<vtkActor>::New();
    auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
    m->SetInputData(pd);
    a->SetMapper(m);
    a->PickableOff();
    view_->renderer()->AddActor(a);
    gripper_.emplace_back(role, a);
    return a;
}

void Scene3D::rebuildGripper() {
    vtkRenderer* ren = view_->renderer();
    for (auto& [role, a] : gripper_)
        ren->RemoveActor(a);
    gripper_.clear();
    cup_.reset();
    const GraspCandidate* c = nullptr;
    if (selection_ && selected_ >= 0)
        for (const auto& k : selection_->candidates)
            if (k.id == selected_)
                c = &k;
    const std::size_t n = c ? c->contacts.size() : 0;
    if (n < 1 || n > 3 || (n == 1 && c->normals.empty())) {
        highlight_->VisibilityOff();
        return;
    }
    // The selected candidate in the highlight colour, drawn like the others but thicker.
    std::vector<std::pair<Vec3, Vec3>> segs;
    if (n == 1)
        segs.emplace_back(c->contacts[0],
                          c->contacts[0] + tickLength() * c->normals[0].normalized());
    else if (n == 2)
        segs.emplace_back(c->contacts[0], c->contacts[1]);
    else
        for (std::size_t k = 0; k < 3; ++k)
            segs.emplace_back(c->contacts[k], c->contacts[(k + 1) % 3]);
    auto hl = segments(segs);
    hl->SetVerts(pointCloud(c->contacts)->GetVerts());
    mapperOf(highlight_)->SetInputData(hl);
    highlight_->VisibilityOn();
    // The gripper-view registry: the built-in grippers' own drawings by name; any other gripper
    // is drawn from what it tells the physics (its hand), never as the built-in gripper with the
    // same number of contacts.
    using View = void (Scene3D::*)(const GraspCandidate&);
    static const std::pair<const char*, View> views[] = {
        {"parallel_jaw", &Scene3D::drawParallelJaw},
        {"vacuum", &Scene3D::drawCup},
        {"three_finger", &Scene3D::drawThreeFinger},
    };
    for (const auto& [name, view] : views)
        if (selection_->gripper == name) {
            (this->*view)(*c);
            return;
        }
    drawHand(*c);
}

double Scene3D::tickLength() const {
    // A one-contact candidate's tick is as long as its gripper's cup is wide.
    const Gripper* g = selection_ ? findGripper(selection_->gripper) : nullptr;
    const std::optional<SuctionCup> cup = g ? g->suctionCup(cfg_) : std::nullopt;
    return cup && cup->radius > 0 ? cup->radius : 0.01;
}

void Scene3D::drawHand(const GraspCandidate& c) {
    // A gripper without a view of its own: its hand as the physics trial holds the object, each
    // fingertip a cube at its start pose (x = closing direction), or the cup as a flat box of its
    // lip's diameter on the contact.
    const Gripper* g = findGripper(selection_->gripper);
    if (!g)
        return;
    PhysicsHand hand;
    try {
        hand = g->physicsHand(c, cfg_);
    } catch (const Error&) {
        return; // bad parameters: the selection failed with the same message
    }
    for (std::size_t i = 0; i < hand.fingers.size(); ++i) {
        const PhysicsFingertip& f = hand.fingers[i];
        const Mat3 r = f.start.linear();
        addBox("finger" + std::to_string(i), r.col(0), r.col(1), r.col(2), f.start.translation(),
               {f.size, f.size, f.size});
    }
    if (hand.cup) {
        const Mat3 r = hand.cup->attach.linear();
        const double d = 2 * hand.cup->cup.radius;
        addBox("cup_body", r.col(0), r.col(1), r.col(2), hand.cup->contact - r.col(0) * (0.05 * d),
               {0.1 * d, d, d});
    }
}

void Scene3D::drawParallelJaw(const GraspCandidate& c) {
    // The parallel-jaw gripper at the candidate's approach: two fingers of length jaw_depth on
    // the contacts (outside for squeeze, inside the hole for expand) and the palm behind them.
    // Frame: x = grasp axis (p1 -> p2), z = approach, y = z x x.
    const auto& pj = cfg_.gripper.parallel_jaw;
    const Vec3 x = c.axis.normalized();
    Vec3 z = (c.approach - c.approach.dot(x) * x);
    z = z.norm() > 1e-9 ? z.normalized() : x.unitOrthogonal();
    const Vec3 y = z.cross(x);
    const double depth = pj.jaw_depth;
    const double t = std::clamp(0.12 * depth, 0.002, 0.01); // finger thickness (drawing only)
    const double breadth = std::clamp(0.3 * depth, 0.006, 0.025);
    const double tip = 0.1 * depth; // fingertips slightly past the contacts
    const double side = c.mode == "expand" ? -1.0 : 1.0;
    const Vec3 alongDepth = z * ((2 * tip - depth) / 2);
    const double palmWidth = c.width + 2 * t;
    addBox("finger0", x, y, z, c.contacts[0] - side * x * (t / 2) + alongDepth,
           {t, breadth, depth});
    addBox("finger1", x, y, z, c.contacts[1] + side * x * (t / 2) + alongDepth,
           {t, breadth, depth});
    addBox("palm", x, y, z, c.center + z * (tip - depth - t / 2), {palmWidth, breadth, t});
    addBox("wrist", x, y, z, c.center + z * (tip - depth - t - 0.02), {t * 1.5, t * 1.5, 0.04});
}

void Scene3D::drawCup(const GraspCandidate& c) {
    if (!prepared_ || !prepared_->scene)
        return;
    // The cup as the filters saw it: the same ring rays, hits and plane fit (core), measured
    // here on selection (2 x ring_samples + 2 rays).
    const auto t0 = std::chrono::steady_clock::now();
    try {
        cup_ = VacuumGripper::cupPose(c, *prepared_->scene, cfg_);
    } catch (const Error&) {
        return; // bad parameters: the selection failed with the same message
    }
    cupMs_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const CupPose& cup = *cup_;
    const CupAnalysis& A = cup.analysis;
    const double r = cup.lipRadius;

    // Bellows and shaft: a tube around the axis, lip radius at the seated lip narrowing to the
    // shaft over 0.8 r, then the shaft up to approach_length (the cylinder tested free).
    const double neck = 0.8 * r, shaftR = 0.3 * r;
    std::vector<Vec3> axisPts = {cup.lipCenter, cup.lipCenter + cup.axis * neck};
    std::vector<double> radii = {r, shaftR};
    if (cup.shaftLength > neck) {
        axisPts.push_back(cup.lipCenter + cup.axis * cup.shaftLength);
        radii.push_back(shaftR);
    }
    // Open at the lip (a cap there would lie in the face and flicker with it).
    vtkActor* body = addGripperActor("cup_body", tube(axisPts, radii, 48, false));
    body->GetProperty()->SetColor(kGripperColor[0], kGripperColor[1], kGripperColor[2]);
    body->GetProperty()->SetOpacity(0.35);

    vtkActor* lip =
        addGripperActor("cup_lip", regularPolygon(cup.lipCenter, cup.axis, r, 96, false));
    lip->GetProperty()->SetColor(1.0, 1.0, 1.0);
    lip->GetProperty()->SetLineWidth(4);
    lip->GetProperty()->RenderLinesAsTubesOn();

    // Ring rays (from the lifted lip points down to the hit or the ray's end) and ring hits,
    // green when the ray hit the surface within 2 x compliance, red when it missed.
    std::vector<std::pair<Vec3, Vec3>> rays;
    std::vector<bool> ok;
    for (std::size_t k = 0; k < A.ringHits.size(); ++k) {
        rays.emplace_back(A.ringStart[k], A.ringHits[k]);
        ok.push_back(A.ringHit[k] != 0);
    }
    auto rayData = segments(rays);
    rayData->GetCellData()->SetScalars(hitColors(ok));
    vtkActor* rayActor = addGripperActor("ring_rays", rayData);
    rayActor->GetProperty()->SetLineWidth(2);
    mapperOf(rayActor)->SetColorModeToDirectScalars();
    mapperOf(rayActor)->SetScalarModeToUseCellData();
    auto hitData = pointCloud(A.ringHits);
    hitData->GetPointData()->SetScalars(hitColors(ok));
    vtkActor* hits = addGripperActor("ring_hits", hitData);
    hits->GetProperty()->SetPointSize(8);
    hits->GetProperty()->RenderPointsAsSpheresOn();
    mapperOf(hits)->SetColorModeToDirectScalars();
    mapperOf(hits)->SetScalarModeToUsePointData();

    // The least-squares plane of the ring hits, a translucent disk a little wider than the lip.
    if (A.fitted) {
        vtkActor* plane = addGripperActor(
            "seal_plane", regularPolygon(A.planePoint, A.planeNormal, 1.4 * r, 96, true));
        plane->GetProperty()->SetColor(0.70, 0.45, 1.0);
        plane->GetProperty()->SetOpacity(0.45);
        plane->GetProperty()->LightingOff();
        // The disk lies in the face it was fitted to; the actor is shifted 0.5 % of the lip
        // radius along the plane normal so it does not flicker with that face (VTK resolves no
        // coincident topology by default). Its points stay in the fitted plane.
        const Vec3 lift = 0.005 * r * A.planeNormal;
        plane->SetPosition(lift.x(), lift.y(), lift.z());
    }
}

void Scene3D::drawThreeFinger(const GraspCandidate& c) {
    const ThreeFingerHand h = threeFingerHand(c, cfg_);
    if (!h.valid)
        return;
    // Finger k: a box from its contact back along -approach for finger_length (its tip a little
    // past the contact), on the outer side of the contact; frame x = outward (the finger closed
    // along -x), z = approach, y = z x x.
    const double L = h.fingerLength;
    const double t = std::clamp(0.12 * L, 0.002, 0.01); // finger thickness (drawing only)
    const double breadth = std::clamp(0.3 * L, 0.006, 0.025);
    const double tip = 0.1 * L;
    const Vec3& z = h.approach;
    for (std::size_t k = 0; k < 3; ++k) {
        Vec3 x = h.outward[k] - h.outward[k].dot(z) * z;
        x = x.norm() > 1e-9 ? x.normalized() : z.unitOrthogonal();
        const Vec3 y = z.cross(x);
        addBox("finger" + std::to_string(k), x, y, z, h.tip[k] + x * (t / 2) + z * ((tip - L) / 2),
               {t, breadth, L + tip});
    }
    // The palm: a triangular plate behind the finger bases (its corners just outside them), and
    // the wrist behind its centre.
    std::array<Vec3, 3> corners;
    for (std::size_t k = 0; k < 3; ++k)
        corners[k] = h.base[k] + h.outward[k] * t;
    vtkActor* palm = addGripperActor("palm", prism(corners, -z * t));
    palm->GetProperty()->SetColor(kGripperColor[0], kGripperColor[1], kGripperColor[2]);
    palm->GetProperty()->SetOpacity(0.6);
    const double wristR = std::clamp(0.1 * L, 0.003, 0.015);
    vtkActor* wrist = addGripperActor(
        "wrist", tube({h.palm - z * t, h.palm - z * (t + 0.04)}, {wristR, wristR}, 32, true));
    wrist->GetProperty()->SetColor(kGripperColor[0], kGripperColor[1], kGripperColor[2]);
    wrist->GetProperty()->SetOpacity(0.6);
}

void Scene3D::setCameras(const std::vector<CameraPose>& poses, const Config& cfg) {
    vtkRenderer* ren = view_->renderer();
    for (auto& a : frustums_)
        ren->RemoveActor(a);
    frustums_.clear();
    const CameraIntrinsics K = CameraIntrinsics::fromConfig(cfg.camera);
    const double s = 0.06; // frustum depth drawn (m)
    const Vec3 corners[4] = {K.backproject(0, 0) * s, K.backproject(K.width, 0) * s,
                             K.backproject(K.width, K.height) * s, K.backproject(0, K.height) * s};
    std::vector<std::pair<Vec3, Vec3>> segs;
    for (int i = 0; i < 4; ++i) {
        segs.emplace_back(Vec3::Zero(), corners[i]);
        segs.emplace_back(corners[i], corners[(i + 1) % 4]);
    }
    // "Up" marker: image row 0 is up in the picture (y down in the camera frame).
    segs.emplace_back(corners[0], Vec3(0, corners[0].y() * 1.3, s));
    segs.emplace_back(Vec3(0, corners[0].y() * 1.3, s), corners[1]);
    auto pd = segments(segs);
    const std::size_t shown = std::min<std::size_t>(poses.size(), 200);
    for (std::size_t i = 0; i < shown; ++i) {
        auto a = vtkSmartPointer<vtkActor>::New();
        auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
        m->SetInputData(pd);
        a->SetMapper(m);
        a->SetUserMatrix(toVtk(poses[i].T_world_camera.matrix()));
        a->PickableOff();
        a->SetVisibility(showCameras_);
        ren->AddActor(a);
        frustums_.push_back(a);
    }
    setActiveCamera(activeCamera_);
}

void Scene3D::setActiveCamera(int index) {
    activeCamera_ = index;
    for (std::size_t i = 0; i < frustums_.size(); ++i) {
        const bool on = int(i) == index;
        frustums_[i]->GetProperty()->SetColor(on ? 1.0 : 0.55, on ? 0.85 : 0.8, on ? 0.1 : 1.0);
        frustums_[i]->GetProperty()->SetLineWidth(on ? 3 : 1);
    }
    render();
}

void Scene3D::setPointCloud(std::shared_ptr<const ViewResult> view, const Config& cfg, bool noisy) {
    if (!view) {
        cloud_->VisibilityOff();
        render();
        return;
    }
    const CameraIntrinsics K = CameraIntrinsics::fromConfig(cfg.camera);
    const DepthImage& img = noisy ? view->noisy : view->clean;
    const std::vector<float> xyz = organizedPointCloud(img, K);
    std::vector<Vec3> p;
    const std::size_t n = xyz.size() / 3;
    const std::size_t stride = std::max<std::size_t>(1, n / 150000);
    for (std::size_t i = 0; i < n; i += stride)
        if (xyz[3 * i + 2] > 0)
            p.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    mapperOf(cloud_)->SetInputData(pointCloud(p));
    mapperOf(cloud_)->ScalarVisibilityOff();
    cloud_->SetUserMatrix(toVtk(view->pose.T_world_camera.matrix()));
    cloud_->VisibilityOn();
    render();
}

int Scene3D::cloudPoints() const {
    if (!cloud_->GetVisibility())
        return 0;
    return int(mapperOf(cloud_)->GetInput()->GetNumberOfPoints());
}

bool Scene3D::legendVisible() const {
    return legend_->GetVisibility() != 0;
}

void Scene3D::setMeshStyle(MeshStyle s) {
    vtkProperty* p = mesh_->GetProperty();
    p->SetOpacity(s == MeshStyle::Transparent ? 0.45 : 1.0);
    if (s == MeshStyle::Wireframe)
        p->SetRepresentationToWireframe();
    else
        p->SetRepresentationToSurface();
    render();
}

void Scene3D::setShowSamples(bool on) {
    showSamples_ = on;
    rebuildSamples();
    render();
}

void Scene3D::setColorSamplesByCurvature(bool on) {
    curvatureColors_ = on;
    rebuildSamples();
    render();
}

void Scene3D::setShowRejected(bool on) {
    showRejected_ = on;
    rebuildRejected();
    render();
}

void Scene3D::setShowCameras(bool on) {
    showCameras_ = on;
    for (auto& a : frustums_)
        a->SetVisibility(on);
    render();
}

void Scene3D::setColorMetric(const std::string& metric) {
    metric_ = metric;
    rebuildCandidates();
    render();
}

void Scene3D::setSelected(CandidateId id) {
    selected_ = id;
    rebuildGripper();
    render();
}

CandidateId Scene3D::pick(QPoint pos) const {
    if (!selection_ || !lines_->GetVisibility())
        return -1;
    const qreal dpr = view_->devicePixelRatioF();
    const int* sz = view_->renderWindow()->GetSize();
    const double x = pos.x() * dpr, y = sz[1] - 1 - pos.y() * dpr;
    if (!picker_->Pick(x, y, 0, view_->renderer()))
        return -1;
    const vtkIdType cell = picker_->GetCellId();
    if (cell < 0)
        return -1;
    return std::size_t(cell) < cellCandidate_.size() ? cellCandidate_[std::size_t(cell)] : -1;
}

QPoint Scene3D::project(const Vec3& world) const {
    vtkRenderer* ren = view_->renderer();
    ren->SetWorldPoint(world.x(), world.y(), world.z(), 1.0);
    ren->WorldToDisplay();
    double d[3];
    ren->GetDisplayPoint(d);
    const qreal dpr = view_->devicePixelRatioF();
    const int* sz = view_->renderWindow()->GetSize();
    return QPoint(int(std::lround(d[0] / dpr)), int(std::lround((sz[1] - 1 - d[1]) / dpr)));
}

} // namespace gf::ui
