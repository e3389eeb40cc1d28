#include "ui/Scene3D.h"

#include "core/metrics/Metric.h"
#include "ui/VtkView.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellPicker.h>
#include <vtkCoordinate.h>
#include <vtkCubeSource.h>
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
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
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
    std::vector<std::pair<Vec3, Vec3>> segs;
    std::vector<Vec3> pts;
    std::vector<double> values, pointValues;
    if (selection_)
        for (const auto& c : selection_->candidates) {
            if (c.contacts.size() < 2)
                continue;
            segs.emplace_back(c.contacts[0], c.contacts[1]);
            const double v = candidateValue(c, metric_);
            values.push_back(v);
            for (int k = 0; k < 2; ++k) {
                pts.push_back(c.contacts[std::size_t(k)]);
                pointValues.push_back(v);
            }
        }
    shownCandidates_ = int(segs.size());
    auto pd = segments(segs);
    pd->GetCellData()->SetScalars(scalars(values, "metric"));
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
    std::vector<std::pair<Vec3, Vec3>> segs;
    std::vector<double> filter;
    const int nf = selection_ ? int(selection_->funnel.size()) : 0;
    if (showRejected_ && selection_ && samples_) {
        const auto& rej = selection_->rejected;
        const auto& s = samples_->samples;
        // Deterministic stride subsample: at most kMaxRejected lines.
        const std::size_t stride =
            std::max<std::size_t>(1, (rej.size() + kMaxRejected - 1) / kMaxRejected);
        for (std::size_t i = 0; i < rej.size(); i += stride) {
            const Rejection& r = rej[i];
            if (r.samples[0] < 0 || r.samples[1] < 0 || std::size_t(r.samples[0]) >= s.size() ||
                std::size_t(r.samples[1]) >= s.size())
                continue;
            segs.emplace_back(s[std::size_t(r.samples[0])].position,
                              s[std::size_t(r.samples[1])].position);
            filter.push_back(r.filter);
        }
    }
    shownRejected_ = int(segs.size());
    auto pd = segments(segs);
    pd->GetCellData()->SetScalars(scalars(filter, "filter"));
    mapperOf(rejected_)->SetInputData(pd);
    const int n = std::max(1, nf);
    filterLut_->SetNumberOfTableValues(n);
    for (int i = 0; i < n; ++i) {
        const double* c = kFilterColors[i % 8];
        filterLut_->SetTableValue(i, c[0], c[1], c[2], 1.0);
    }
    filterLut_->SetTableRange(-0.5, n - 0.5);
    rejected_->SetVisibility(!segs.empty());

    legend_->SetNumberOfEntries(nf);
    auto square = pointCloud({Vec3(0, 0, 0)});
    for (int i = 0; i < nf; ++i) {
        double c[3] = {kFilterColors[i % 8][0], kFilterColors[i % 8][1], kFilterColors[i % 8][2]};
        legend_->SetEntry(i, square,
                          ("rejected by " + selection_->funnel[std::size_t(i)].name).c_str(), c);
    }
    legend_->SetVisibility(showRejected_ && nf > 0);
}

void Scene3D::rebuildGripper() {
    vtkRenderer* ren = view_->renderer();
    for (auto& a : gripper_)
        ren->RemoveActor(a);
    gripper_.clear();
    const GraspCandidate* c = nullptr;
    if (selection_ && selected_ >= 0)
        for (const auto& k : selection_->candidates)
            if (k.id == selected_)
                c = &k;
    if (!c || c->contacts.size() < 2) {
        highlight_->VisibilityOff();
        return;
    }
    auto hl = segments({{c->contacts[0], c->contacts[1]}});
    hl->SetVerts(pointCloud({c->contacts[0], c->contacts[1]})->GetVerts());
    mapperOf(highlight_)->SetInputData(hl);
    highlight_->VisibilityOn();

    // The parallel-jaw gripper at the candidate's approach: two fingers of length jaw_depth on
    // the contacts (outside for squeeze, inside the hole for expand) and the palm behind them.
    // Frame: x = grasp axis (p1 -> p2), z = approach, y = z x x.
    const auto& pj = cfg_.gripper.parallel_jaw;
    const Vec3 x = c->axis.normalized();
    Vec3 z = (c->approach - c->approach.dot(x) * x);
    z = z.norm() > 1e-9 ? z.normalized() : x.unitOrthogonal();
    const Vec3 y = z.cross(x);
    const double depth = pj.jaw_depth;
    const double t = std::clamp(0.12 * depth, 0.002, 0.01); // finger thickness (drawing only)
    const double breadth = std::clamp(0.3 * depth, 0.006, 0.025);
    const double tip = 0.1 * depth; // fingertips slightly past the contacts
    const double side = c->mode == "expand" ? -1.0 : 1.0;
    struct Box {
        Vec3 center, size;
    };
    std::vector<Box> boxes;
    const Vec3 alongDepth = z * ((2 * tip - depth) / 2);
    boxes.push_back({c->contacts[0] - side * x * (t / 2) + alongDepth, {t, breadth, depth}});
    boxes.push_back({c->contacts[1] + side * x * (t / 2) + alongDepth, {t, breadth, depth}});
    const double palmWidth = c->width + 2 * t;
    boxes.push_back({c->center + z * (tip - depth - t / 2), {palmWidth, breadth, t}});
    boxes.push_back({c->center + z * (tip - depth - t - 0.02), {t * 1.5, t * 1.5, 0.04}}); // wrist
    Eigen::Matrix4d frame = Eigen::Matrix4d::Identity();
    frame.block<3, 1>(0, 0) = x;
    frame.block<3, 1>(0, 1) = y;
    frame.block<3, 1>(0, 2) = z;
    for (const Box& b : boxes) {
        auto cube = vtkSmartPointer<vtkCubeSource>::New();
        cube->SetXLength(b.size.x());
        cube->SetYLength(b.size.y());
        cube->SetZLength(b.size.z());
        auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
        m->SetInputConnection(cube->GetOutputPort());
        auto a = vtkSmartPointer<vtkActor>::New();
        a->SetMapper(m);
        Eigen::Matrix4d f = frame;
        f.block<3, 1>(0, 3) = b.center;
        a->SetUserMatrix(toVtk(f));
        a->GetProperty()->SetColor(0.40, 0.52, 0.78);
        a->GetProperty()->SetOpacity(0.6);
        a->PickableOff();
        ren->AddActor(a);
        gripper_.push_back(a);
    }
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

void Scene3D::setSelected(int id) {
    selected_ = id;
    rebuildGripper();
    render();
}

int Scene3D::pick(QPoint pos) const {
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
    // Line cells are in candidate order (candidates with two contacts).
    vtkIdType k = 0;
    for (const auto& c : selection_->candidates) {
        if (c.contacts.size() < 2)
            continue;
        if (k++ == cell)
            return c.id;
    }
    return -1;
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
