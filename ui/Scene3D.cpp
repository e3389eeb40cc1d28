#include "ui/Scene3D.h"

#include "core/grippers/Gripper.h"
#include "core/metrics/Metric.h"
#include "ui/GripperDrawing.h"
#include "ui/TrialReplay.h"
#include "ui/VtkGeometry.h"
#include "ui/VtkView.h"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellPicker.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLookupTable.h>
#include <vtkMath.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTextRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace gf::ui {

namespace {

/// The mesh colour (tests look for it in the framebuffer).
constexpr double kMeshColor[3] = {0.86, 0.62, 0.30};

/// Distinct colours for the funnel's filters (rejected pairs).
const double kFilterColors[][3] = {{0.89, 0.10, 0.11}, {0.22, 0.49, 0.72}, {0.30, 0.69, 0.29},
                                   {0.60, 0.31, 0.64}, {1.00, 0.50, 0.00}, {0.65, 0.34, 0.16},
                                   {0.97, 0.51, 0.75}, {0.60, 0.60, 0.60}};

/// Overlay text: white on the dark legend box / the view's dark background, 13 px (the size of
/// the application's own widget text), the colour bar's title bold.
constexpr int kFontPx = 13;
constexpr int kBarLabels = 5;
constexpr int kBarSegments = 32;

void styleText(vtkTextProperty* p, int px, bool bold) {
    p->SetFontFamilyToArial();
    p->SetFontSize(px);
    p->SetBold(bold);
    p->SetColor(1.0, 1.0, 1.0);
    p->SetShadow(false);
    p->SetJustificationToLeft();
    p->SetVerticalJustificationToCentered();
}

/// Pixel width and height of `text` in `p` (0 when it cannot be measured).
std::pair<int, int> textSize(vtkTextProperty* p, const std::string& text, int dpi) {
    int bb[4] = {0, 0, 0, 0};
    if (text.empty() || !vtkTextRenderer::GetInstance() ||
        !vtkTextRenderer::GetInstance()->GetBoundingBox(p, text, bb, dpi))
        return {0, 0};
    return {bb[1] - bb[0] + 1, bb[3] - bb[2] + 1};
}

/// An axis-aligned rectangle (x0, y0)-(x1, y1) as one quad of a 2D polydata.
void addQuad(vtkPoints* pts, vtkCellArray* polys, double x0, double y0, double x1, double y1) {
    const vtkIdType b = pts->GetNumberOfPoints();
    pts->InsertNextPoint(x0, y0, 0);
    pts->InsertNextPoint(x1, y0, 0);
    pts->InsertNextPoint(x1, y1, 0);
    pts->InsertNextPoint(x0, y1, 0);
    const vtkIdType q[4] = {b, b + 1, b + 2, b + 3};
    polys->InsertNextCell(4, q);
}

vtkSmartPointer<vtkActor2D> makeActor2D() {
    auto a = vtkSmartPointer<vtkActor2D>::New();
    auto m = vtkSmartPointer<vtkPolyDataMapper2D>::New();
    m->SetInputData(vtkSmartPointer<vtkPolyData>::New());
    a->SetMapper(m);
    a->PickableOff();
    return a;
}

vtkPolyDataMapper2D* mapper2DOf(vtkActor2D* a) {
    return vtkPolyDataMapper2D::SafeDownCast(a->GetMapper());
}

std::string barLabel(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

} // namespace

double candidateValue(const GraspCandidate& c, const std::string& metric) {
    if (metric.empty() || metric == "width")
        return c.width;
    auto it = c.metrics.find(metric);
    return it == c.metrics.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

Scene3D::Scene3D(VtkView* view, QObject* parent)
    : QObject(parent), view_(view), renderer_(view->renderer()) {
    meshProperty_ = vtkSmartPointer<vtkProperty>::New();
    meshProperty_->SetColor(kMeshColor[0], kMeshColor[1], kMeshColor[2]);
    meshProperty_->SetSpecular(0.2);
    meshProperty_->SetSpecularPower(20);
    meshProperty_->SetAmbient(0.15);
    placeholder_ = makeActor(); // the mesh actor while no object is shown
    placeholder_->SetProperty(meshProperty_);
    placeholder_->PickableOff();
    mesh_ = placeholder_;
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
    frustums_ = makeActor();
    frustums_->GetProperty()->SetColor(0.55, 0.8, 1.0);
    frustums_->GetProperty()->SetLineWidth(1);
    frustums_->PickableOff();
    activeFrustum_ = makeActor();
    activeFrustum_->GetProperty()->SetColor(1.0, 0.85, 0.1);
    activeFrustum_->GetProperty()->SetLineWidth(3);
    activeFrustum_->PickableOff();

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

    preview_ = makeActor();
    preview_->GetProperty()->SetColor(1.0, 0.2, 0.9); // magenta: nothing else is drawn so
    preview_->GetProperty()->SetLineWidth(4);
    preview_->GetProperty()->SetPointSize(9);
    preview_->GetProperty()->RenderLinesAsTubesOn();
    preview_->PickableOff();

    picker_ = vtkSmartPointer<vtkCellPicker>::New();
    picker_->SetTolerance(0.006);
    picker_->PickFromListOn();
    picker_->AddPickList(lines_);

    for (vtkProp* p :
         std::initializer_list<vtkProp*>{mesh_, samplesActor_, rejected_, lines_, contacts_,
                                         highlight_, preview_, cloud_, frustums_, activeFrustum_})
        renderer_->AddActor(p);
    gripper_ = std::make_unique<GripperDrawing>(renderer_);
    replay_ = std::make_unique<TrialReplay>(renderer_);

    // The colour bar's strip: a renderer of its own at the right edge, with the view's
    // background, that the mouse does not rotate.
    barStrip_ = vtkSmartPointer<vtkRenderer>::New();
    double c1[3], c2[3];
    renderer_->GetBackground(c1);
    renderer_->GetBackground2(c2);
    barStrip_->SetBackground(c1);
    barStrip_->SetBackground2(c2);
    barStrip_->SetGradientBackground(renderer_->GetGradientBackground());
    barStrip_->InteractiveOff();
    barStrip_->DrawOff();
    view_->renderWindow()->AddRenderer(barStrip_);
    bar_ = makeActor2D();
    mapper2DOf(bar_)->SetLookupTable(metricLut_);
    mapper2DOf(bar_)->UseLookupTableScalarRangeOn();
    mapper2DOf(bar_)->SetScalarModeToUsePointData();
    barTicks_ = makeActor2D();
    barTicks_->GetProperty()->SetColor(1, 1, 1);
    barStrip_->AddActor2D(bar_);
    barStrip_->AddActor2D(barTicks_);
    for (int i = 0; i < kBarLabels; ++i) {
        auto t = vtkSmartPointer<vtkTextActor>::New();
        styleText(t->GetTextProperty(), kFontPx, false);
        t->PickableOff();
        barStrip_->AddActor2D(t);
        barLabels_.push_back(t);
    }
    barTitle_ = vtkSmartPointer<vtkTextActor>::New();
    styleText(barTitle_->GetTextProperty(), kFontPx, true);
    barTitle_->GetTextProperty()->SetVerticalJustificationToTop();
    barTitle_->PickableOff();
    barStrip_->AddActor2D(barTitle_);

    legendBox_ = makeActor2D();
    legendBox_->GetProperty()->SetColor(0.06, 0.06, 0.08);
    legendBox_->GetProperty()->SetOpacity(0.85);
    legendSwatches_ = makeActor2D();
    mapper2DOf(legendSwatches_)->SetColorModeToDirectScalars();
    mapper2DOf(legendSwatches_)->SetScalarModeToUseCellData();
    renderer_->AddActor2D(legendBox_);
    renderer_->AddActor2D(legendSwatches_);

    layoutCallback_ = vtkSmartPointer<vtkCallbackCommand>::New();
    layoutCallback_->SetClientData(this);
    layoutCallback_->SetCallback(&Scene3D::onStartRender);
    view_->renderWindow()->AddObserver(vtkCommand::StartEvent, layoutCallback_);
    applyVisibility();
}

Scene3D::~Scene3D() {
    if (view_->renderWindow())
        view_->renderWindow()->RemoveObserver(layoutCallback_);
}

void Scene3D::render() {
    view_->requestRender();
}

double Scene3D::tickLength() const {
    // A one-contact candidate's tick is as long as its gripper's cup is wide.
    const Gripper* g = selection_ ? findGripper(selection_->gripper) : nullptr;
    const std::optional<SuctionCup> cup = g ? g->suctionCup(cfg_) : std::nullopt;
    return cup && cup->radius > 0 ? cup->radius : 0.01;
}

bool Scene3D::shown(CandidateId id) const {
    return !shownIds_ || std::binary_search(shownIds_->begin(), shownIds_->end(), id);
}

void Scene3D::setObject(std::shared_ptr<const PreparedObject> prepared,
                        std::shared_ptr<const SampleSet> samples,
                        std::shared_ptr<const SelectionResult> selection, const Config& cfg) {
    cfg_ = cfg;
    const bool newMesh = prepared != prepared_;
    prepared_ = std::move(prepared);
    samples_ = std::move(samples);
    if (selection != selection_)
        selected_ = -1;
    selection_ = std::move(selection);
    if (newMesh) {
        // Drop the actors of objects that are gone; keep the others (and their GPU buffers).
        for (auto it = meshes_.begin(); it != meshes_.end();) {
            if (it->second.owner.expired()) {
                renderer_->RemoveActor(it->second.actor);
                it = meshes_.erase(it);
            } else {
                it->second.actor->VisibilityOff();
                ++it;
            }
        }
        mesh_ = placeholder_;
        if (prepared_) {
            MeshEntry& e = meshes_[prepared_.get()];
            if (!e.actor || e.owner.expired()) {
                if (e.actor)
                    renderer_->RemoveActor(e.actor);
                e.owner = prepared_;
                e.actor = makeActor();
                e.actor->SetProperty(meshProperty_);
                e.actor->PickableOff();
                mapperOf(e.actor)->SetInputData(meshPolyData(prepared_->mesh.mesh));
                renderer_->AddActor(e.actor);
            }
            mesh_ = e.actor;
        }
        mesh_->SetUserMatrix(nullptr);
    }
    rebuildSamples();
    rebuildCandidates();
    rebuildRejected();
    rebuildGripper();
    if (newMesh)
        resetCamera();
    render();
}

void Scene3D::applyVisibility() {
    const bool replay = replay_ && replay_->active();
    mesh_->SetVisibility(prepared_ != nullptr);
    samplesActor_->SetVisibility(!replay && showSamples_ && samples_ && !samples_->samples.empty());
    lines_->SetVisibility(!replay && !cellCandidate_.empty());
    contacts_->SetVisibility(!replay && !cellCandidate_.empty());
    rejected_->SetVisibility(!replay && shownRejected_ > 0);
    highlight_->SetVisibility(!replay && mapperOf(highlight_)->GetInput()->GetNumberOfPoints() > 0);
    preview_->SetVisibility(!replay && highlightedCount_ > 0);
    gripper_->setVisible(!replay);
    frustums_->SetVisibility(!replay && showCameras_ && frustumCount_ > 0);
    activeFrustum_->SetVisibility(!replay && showCameras_ && activeCamera_ >= 0 &&
                                  activeCamera_ < frustumCount_);
    if (replay)
        cloud_->VisibilityOff();
    const bool bar = !replay && barVisible_;
    barStrip_->SetDraw(bar);
    const bool legend = !replay && legendVisible_;
    legendBox_->SetVisibility(legend);
    legendSwatches_->SetVisibility(legend);
    for (auto& t : legendText_)
        t->SetVisibility(legend);
}

void Scene3D::showTrialFrame(const TrialFrame& frame, const std::string& gripper, double fingerSize,
                             double cupRadius, const Vec3& gravity) {
    replay_->show(frame, gripper, fingerSize, cupRadius, gravity, mesh_, prepared_.get());
    applyVisibility();
    render();
}

void Scene3D::endTrialReplay() {
    if (!replay_->active())
        return;
    replay_->end(mesh_);
    rebuildSamples();
    rebuildCandidates();
    rebuildRejected();
    rebuildGripper();
    render();
}

bool Scene3D::replaying() const {
    return replay_->active();
}

vtkActor* Scene3D::meshActor() const {
    return mesh_;
}

const std::vector<vtkSmartPointer<vtkActor>>& Scene3D::trialFingers() const {
    return replay_->fingers();
}

bool Scene3D::gravityArrowVisible() const {
    return replay_->gravityArrowVisible();
}

void Scene3D::resetCamera() {
    if (prepared_) {
        const Vec3 lo = prepared_->mesh.mesh.bboxMin(), hi = prepared_->mesh.mesh.bboxMax();
        double b[6] = {lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z()};
        vtkCamera* cam = renderer_->GetActiveCamera();
        const Vec3 c = 0.5 * (lo + hi);
        cam->SetFocalPoint(c.x(), c.y(), c.z());
        cam->SetPosition(c.x() + 1.0, c.y() - 1.6, c.z() + 1.1);
        cam->SetViewUp(0, 0, 1);
        renderer_->ResetCamera(b);
    } else {
        renderer_->ResetCamera();
    }
    renderer_->ResetCameraClippingRange();
    render();
}

void Scene3D::frameSelected() {
    // The selected candidate's contacts and its gripper's points (not the parts' bounds: those
    // of a tilted jaw are much larger than the jaw).
    std::vector<Vec3> pts = gripper_->worldPoints();
    if (selection_ && selected_ >= 0)
        for (const auto& c : selection_->candidates)
            if (c.id == selected_)
                pts.insert(pts.end(), c.contacts.begin(), c.contacts.end());
    if (pts.empty()) {
        resetCamera();
        return;
    }
    double b[6] = {pts[0].x(), pts[0].x(), pts[0].y(), pts[0].y(), pts[0].z(), pts[0].z()};
    for (const Vec3& p : pts)
        for (int k = 0; k < 3; ++k) {
            b[2 * k] = std::min(b[2 * k], p[k]);
            b[2 * k + 1] = std::max(b[2 * k + 1], p[k]);
        }
    // ResetCamera(bounds) keeps the direction of view and fits the bounding sphere into the
    // scene renderer (its viewport excludes the colour bar strip); the frame is laid out first
    // so that the aspect is the one the next frame draws with.
    layoutOverlays();
    renderer_->ResetCamera(b);
    // The sphere leaves a long, thin hand small: move in until the points span 80 % of the
    // scene (twice, for the perspective).
    vtkCamera* cam = renderer_->GetActiveCamera();
    for (int pass = 0; pass < 2; ++pass) {
        double extent = 0; // largest |coordinate| of a point in normalized view coordinates
        for (const Vec3& p : pts) {
            renderer_->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
            renderer_->WorldToView();
            double v[3];
            renderer_->GetViewPoint(v);
            extent = std::max({extent, std::abs(v[0]), std::abs(v[1])});
        }
        if (!(extent > 1e-6))
            break;
        cam->Dolly(std::clamp(0.8 / extent, 0.25, 3.0));
        renderer_->ResetCameraClippingRange();
    }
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
    applyVisibility();
}

void Scene3D::rebuildCandidates() {
    // One pickable line cell per segment: a cup's tick along its axis (one cell), a pair's
    // p1 p2 (one cell), a triple's triangle (three cells); cellCandidate_ maps cells to ids.
    std::vector<std::pair<Vec3, Vec3>> segs;
    std::vector<Vec3> pts;
    std::vector<double> values, cellValues, pointValues;
    cellCandidate_.clear();
    const double tick = tickLength(); // drawn length of a cup's axis tick
    std::vector<std::pair<Vec3, Vec3>> previewSegs;
    std::vector<Vec3> previewPts;
    prunedShown_ = 0;
    if (selection_)
        for (const auto& c : selection_->candidates) {
            const std::size_t n = c.contacts.size();
            if (n < 1 || n > 3 || (n == 1 && c.normals.empty()) || !shown(c.id))
                continue;
            const bool pruned = c.status == "pruned";
            if (pruned && hidePruned_)
                continue;
            prunedShown_ += pruned ? 1 : 0;
            // A pruned candidate is drawn in the lookup table's NaN colour (grey) and stays out
            // of the colour bar's range.
            const double v =
                pruned ? std::numeric_limits<double>::quiet_NaN() : candidateValue(c, metric_);
            if (std::binary_search(highlighted_.begin(), highlighted_.end(), (long long)c.id)) {
                if (n == 1)
                    previewSegs.emplace_back(c.contacts[0],
                                             c.contacts[0] + tick * c.normals[0].normalized());
                else
                    for (std::size_t k = 0; k < (n == 2 ? 1 : 3); ++k)
                        previewSegs.emplace_back(c.contacts[k], c.contacts[(k + 1) % n]);
                previewPts.insert(previewPts.end(), c.contacts.begin(), c.contacts.end());
            }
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
    highlightedCount_ = 0;
    for (const auto& c : selection_ ? selection_->candidates : std::vector<GraspCandidate>{})
        highlightedCount_ +=
            std::binary_search(highlighted_.begin(), highlighted_.end(), (long long)c.id) &&
            shown(c.id) && !(hidePruned_ && c.status == "pruned");
    auto pv = segments(previewSegs);
    pv->SetVerts(pointCloud(previewPts)->GetVerts());
    mapperOf(preview_)->SetInputData(pv);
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
    barLo_ = lo;
    barHi_ = hi;
    barTitle_->SetInput(title.c_str());
    for (int i = 0; i < kBarLabels; ++i)
        barLabels_[std::size_t(i)]->SetInput(
            barLabel(lo + (hi - lo) * double(i) / double(kBarLabels - 1)).c_str());
    barVisible_ = !segs.empty();
    applyVisibility();
}

void Scene3D::setHidePruned(bool hide) {
    if (hide == hidePruned_)
        return;
    hidePruned_ = hide;
    rebuildCandidates();
    render();
}

void Scene3D::setHighlighted(std::vector<long long> ids) {
    std::sort(ids.begin(), ids.end());
    if (ids == highlighted_)
        return;
    highlighted_ = std::move(ids);
    rebuildCandidates();
    render();
}

std::vector<long long> Scene3D::candidatesInRect(const QRect& rect) const {
    std::vector<long long> out;
    if (!selection_)
        return out;
    for (const auto& c : selection_->candidates) {
        if (c.contacts.empty() || !shown(c.id) || (hidePruned_ && c.status == "pruned"))
            continue;
        bool inside = true;
        for (const Vec3& p : c.contacts)
            inside = inside && rect.contains(project(p));
        if (inside)
            out.push_back((long long)c.id);
    }
    return out;
}

void Scene3D::setShownCandidates(std::optional<std::vector<CandidateId>> ids) {
    if (ids)
        std::sort(ids->begin(), ids->end());
    if (ids == shownIds_)
        return;
    shownIds_ = std::move(ids);
    rebuildCandidates();
    render();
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

    // The legend: one white line per filter beside a swatch of its colour.
    const std::size_t entries = std::size_t(showRejected_ ? nf : 0);
    while (legendText_.size() > entries) {
        renderer_->RemoveActor2D(legendText_.back());
        legendText_.pop_back();
    }
    while (legendText_.size() < entries) {
        auto t = vtkSmartPointer<vtkTextActor>::New();
        styleText(t->GetTextProperty(), kFontPx, false);
        t->PickableOff();
        renderer_->AddActor2D(t);
        legendText_.push_back(t);
    }
    for (std::size_t i = 0; i < entries; ++i)
        legendText_[i]->SetInput(("rejected by " + selection_->funnel[i].name).c_str());
    legendVisible_ = entries > 0;
    applyVisibility();
}

std::vector<std::string> Scene3D::legendEntries() const {
    std::vector<std::string> out;
    for (const auto& t : legendText_)
        out.push_back(t->GetInput() ? t->GetInput() : "");
    return out;
}

int Scene3D::gripperParts() const {
    return gripper_->parts();
}

std::vector<std::string> Scene3D::gripperRoles() const {
    return gripper_->roles();
}

vtkActor* Scene3D::gripperActor(const std::string& role) const {
    return gripper_->actor(role);
}

bool Scene3D::gripperBounds(double b[6]) const {
    return gripper_->bounds(b);
}

const CupPose* Scene3D::selectedCup() const {
    return gripper_->cup();
}

double Scene3D::lastCupMs() const {
    return gripper_->lastCupMs();
}

void Scene3D::rebuildGripper() {
    gripper_->clear();
    const GraspCandidate* c = nullptr;
    if (selection_ && selected_ >= 0)
        for (const auto& k : selection_->candidates)
            if (k.id == selected_)
                c = &k;
    const std::size_t n = c ? c->contacts.size() : 0;
    auto hl = vtkSmartPointer<vtkPolyData>::New();
    if (n >= 1 && n <= 3 && !(n == 1 && c->normals.empty())) {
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
        hl = segments(segs);
        hl->SetVerts(pointCloud(c->contacts)->GetVerts());
        if (prepared_)
            gripper_->draw(selection_->gripper, *c, *prepared_, cfg_);
    }
    mapperOf(highlight_)->SetInputData(hl);
    applyVisibility();
}

void Scene3D::setCameras(const std::vector<CameraPose>& poses, const Config& cfg) {
    bool same = poses.size() == poses_.size() && cfg.camera == camera_;
    for (std::size_t i = 0; same && i < poses.size(); ++i)
        same = poses[i].T_world_camera.matrix() == poses_[i].T_world_camera.matrix();
    if (same)
        return; // the object's cameras are drawn already (results arrive several times)
    poses_ = poses;
    camera_ = cfg.camera;
    rebuildFrustums();
    render();
}

void Scene3D::rebuildFrustums() {
    const CameraIntrinsics K = CameraIntrinsics::fromConfig(camera_);
    const double s = 0.06; // frustum depth drawn (m)
    const Vec3 corners[4] = {K.backproject(0, 0) * s, K.backproject(K.width, 0) * s,
                             K.backproject(K.width, K.height) * s, K.backproject(0, K.height) * s};
    std::vector<std::pair<Vec3, Vec3>> local;
    for (int i = 0; i < 4; ++i) {
        local.emplace_back(Vec3::Zero(), corners[i]);
        local.emplace_back(corners[i], corners[(i + 1) % 4]);
    }
    // "Up" marker: image row 0 is up in the picture (y down in the camera frame).
    local.emplace_back(corners[0], Vec3(0, corners[0].y() * 1.3, s));
    local.emplace_back(Vec3(0, corners[0].y() * 1.3, s), corners[1]);
    // Every frustum in one polydata (world coordinates), the chosen one in its own actor.
    const std::size_t count = std::min<std::size_t>(poses_.size(), 200);
    std::vector<std::pair<Vec3, Vec3>> all, active;
    for (std::size_t i = 0; i < count; ++i) {
        const Isometry& T = poses_[i].T_world_camera;
        auto& out = int(i) == activeCamera_ ? active : all;
        for (const auto& [a, b] : local)
            out.emplace_back(T * a, T * b);
    }
    frustumCount_ = int(count);
    mapperOf(frustums_)->SetInputData(segments(all));
    mapperOf(activeFrustum_)->SetInputData(segments(active));
    applyVisibility();
}

void Scene3D::setActiveCamera(int index) {
    if (index == activeCamera_)
        return;
    activeCamera_ = index;
    rebuildFrustums();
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
    cloud_->SetVisibility(!replay_->active());
    render();
}

int Scene3D::cloudPoints() const {
    if (!cloud_->GetVisibility())
        return 0;
    return int(mapperOf(cloud_)->GetInput()->GetNumberOfPoints());
}

bool Scene3D::legendVisible() const {
    return legendBox_->GetVisibility() != 0;
}

bool Scene3D::colorBarVisible() const {
    return barStrip_->GetDraw() != 0;
}

QRect Scene3D::sceneRect() const {
    return sceneRect_;
}
QRect Scene3D::colorBarRect() const {
    return colorBarVisible() ? barRect_ : QRect();
}
QRect Scene3D::legendRect() const {
    return legendVisible() ? legendRect_ : QRect();
}
int Scene3D::overlayFontSize() const {
    return kFontPx;
}

void Scene3D::onStartRender(vtkObject*, unsigned long, void* clientData, void*) {
    static_cast<Scene3D*>(clientData)->layoutOverlays();
}

void Scene3D::layoutOverlays() {
    const int* size = view_->renderWindow()->GetSize();
    const int W = size[0], H = size[1];
    if (W <= 0 || H <= 0)
        return;
    const double dpr = std::max(1.0, double(view_->devicePixelRatioF()));
    // Runs before every frame: lay out (measure text, build the bar) only when something it
    // depends on changed.
    std::string key = std::to_string(W) + "x" + std::to_string(H) + "@" + std::to_string(dpr) +
                      (barStrip_->GetDraw() ? "|bar|" : "|nobar|") +
                      (barTitle_->GetInput() ? barTitle_->GetInput() : "") + "|" +
                      std::to_string(barLo_) + ":" + std::to_string(barHi_);
    for (auto& l : barLabels_)
        key += std::string("|") + (l->GetInput() ? l->GetInput() : "");
    for (auto& t : legendText_)
        key += std::string("|L") + (t->GetInput() ? t->GetInput() : "");
    if (key == layoutKey_)
        return;
    layoutKey_ = key;
    const int dpi = view_->renderWindow()->GetDPI();
    const int font = int(std::lround(kFontPx * dpr));
    const int pad = int(std::lround(10 * dpr)), barW = int(std::lround(16 * dpr)),
              gap = int(std::lround(6 * dpr));
    auto toWidget = [&](int x0, int y0, int x1, int y1) { // device px, bottom-left origin
        return QRect(QPoint(int(std::floor(x0 / dpr)), int(std::floor((H - y1) / dpr))),
                     QPoint(int(std::ceil(x1 / dpr)) - 1, int(std::ceil((H - y0) / dpr)) - 1));
    };

    // Colour bar strip: wide enough for the title and for the bar with its widest label.
    int stripW = 0;
    const bool bar = barStrip_->GetDraw() != 0;
    if (bar) {
        for (auto& l : barLabels_)
            l->GetTextProperty()->SetFontSize(font);
        barTitle_->GetTextProperty()->SetFontSize(font);
        int labelW = 0, labelH = font;
        for (auto& l : barLabels_) {
            const auto [w, h] = textSize(l->GetTextProperty(), l->GetInput(), dpi);
            labelW = std::max(labelW, w);
            labelH = std::max(labelH, h);
        }
        const auto [titleW, titleH] = textSize(
            barTitle_->GetTextProperty(), barTitle_->GetInput() ? barTitle_->GetInput() : "", dpi);
        stripW = std::max(titleW, barW + gap + labelW) + 2 * pad;
        stripW = std::min(stripW, W / 2); // a tiny view keeps half of itself for the scene
        const double f = 1.0 - double(stripW) / double(W);
        barStrip_->SetViewport(f, 0, 1, 1);
        // Title at the top; the bar below it, at most 320 px tall, with room for the half
        // heights of its end labels.
        const int top = H - pad - std::max(titleH, font) - gap - labelH / 2;
        const int bottom = std::max(pad + labelH / 2, top - int(std::lround(320 * dpr)));
        barTitle_->SetPosition(pad, H - pad);
        auto pts = vtkSmartPointer<vtkPoints>::New();
        auto strips = vtkSmartPointer<vtkCellArray>::New();
        std::vector<double> values;
        for (int k = 0; k < kBarSegments; ++k) {
            const double t0 = double(k) / kBarSegments, t1 = double(k + 1) / kBarSegments;
            addQuad(pts, strips, pad, bottom + t0 * (top - bottom), pad + barW,
                    bottom + t1 * (top - bottom));
            for (double t : {t0, t0, t1, t1})
                values.push_back(barLo_ + t * (barHi_ - barLo_));
        }
        auto pd = vtkSmartPointer<vtkPolyData>::New();
        pd->SetPoints(pts);
        pd->SetPolys(strips);
        pd->GetPointData()->SetScalars(scalars(values, "value"));
        mapper2DOf(bar_)->SetInputData(pd);
        // A frame around the bar and a tick at each label.
        auto tp = vtkSmartPointer<vtkPoints>::New();
        auto tl = vtkSmartPointer<vtkCellArray>::New();
        auto line = [&](double x0, double y0, double x1, double y1) {
            const vtkIdType a = tp->InsertNextPoint(x0, y0, 0), b = tp->InsertNextPoint(x1, y1, 0);
            const vtkIdType ids[2] = {a, b};
            tl->InsertNextCell(2, ids);
        };
        line(pad, bottom, pad + barW, bottom);
        line(pad + barW, bottom, pad + barW, top);
        line(pad + barW, top, pad, top);
        line(pad, top, pad, bottom);
        for (int i = 0; i < kBarLabels; ++i) {
            const double y = bottom + (top - bottom) * double(i) / double(kBarLabels - 1);
            line(pad + barW, y, pad + barW + gap / 2, y);
            barLabels_[std::size_t(i)]->SetPosition(pad + barW + gap, y);
        }
        auto td = vtkSmartPointer<vtkPolyData>::New();
        td->SetPoints(tp);
        td->SetLines(tl);
        mapper2DOf(barTicks_)->SetInputData(td);
        barRect_ = toWidget(W - stripW, 0, W, H);
    } else {
        barRect_ = QRect();
    }
    renderer_->SetViewport(0, 0, 1.0 - double(stripW) / double(W), 1);
    sceneRect_ = toWidget(0, 0, W - stripW, H);

    // Legend at the top left of the scene: swatch + text per line on a dark box.
    if (!legendText_.empty()) {
        const int lineH = int(std::lround(font * 1.5)), swatch = int(std::lround(font * 0.8));
        int textW = 0;
        for (auto& t : legendText_) {
            t->GetTextProperty()->SetFontSize(font);
            textW = std::max(textW, textSize(t->GetTextProperty(), t->GetInput(), dpi).first);
        }
        const int inner = int(std::lround(8 * dpr));
        const int x0 = pad, y1 = H - pad;
        const int boxW = inner + swatch + gap + textW + inner;
        const int boxH = inner + int(legendText_.size()) * lineH + inner;
        const int y0 = y1 - boxH;
        auto bp = vtkSmartPointer<vtkPoints>::New();
        auto bc = vtkSmartPointer<vtkCellArray>::New();
        addQuad(bp, bc, x0, y0, x0 + boxW, y1);
        auto bd = vtkSmartPointer<vtkPolyData>::New();
        bd->SetPoints(bp);
        bd->SetPolys(bc);
        mapper2DOf(legendBox_)->SetInputData(bd);
        auto sp = vtkSmartPointer<vtkPoints>::New();
        auto sc = vtkSmartPointer<vtkCellArray>::New();
        auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
        colors->SetNumberOfComponents(3);
        for (std::size_t i = 0; i < legendText_.size(); ++i) {
            const double cy = y1 - inner - (double(i) + 0.5) * lineH;
            addQuad(sp, sc, x0 + inner, cy - swatch / 2.0, x0 + inner + swatch, cy + swatch / 2.0);
            const double* c = kFilterColors[i % 8];
            colors->InsertNextTuple3(255 * c[0], 255 * c[1], 255 * c[2]);
            legendText_[i]->SetPosition(x0 + inner + swatch + gap, cy);
        }
        auto sd = vtkSmartPointer<vtkPolyData>::New();
        sd->SetPoints(sp);
        sd->SetPolys(sc);
        sd->GetCellData()->SetScalars(colors);
        mapper2DOf(legendSwatches_)->SetInputData(sd);
        legendRect_ = toWidget(x0, y0, x0 + boxW, y1);
    } else {
        legendRect_ = QRect();
    }
}

void Scene3D::setMeshStyle(MeshStyle s) {
    meshProperty_->SetOpacity(s == MeshStyle::Transparent ? 0.45 : 1.0);
    if (s == MeshStyle::Wireframe)
        meshProperty_->SetRepresentationToWireframe();
    else
        meshProperty_->SetRepresentationToSurface();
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
    applyVisibility();
    render();
}

void Scene3D::setColorMetric(const std::string& metric) {
    if (metric == metric_)
        return;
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
    if (!picker_->Pick(x, y, 0, renderer_))
        return -1;
    const vtkIdType cell = picker_->GetCellId();
    if (cell < 0)
        return -1;
    return std::size_t(cell) < cellCandidate_.size() ? cellCandidate_[std::size_t(cell)] : -1;
}

QPoint Scene3D::project(const Vec3& world) const {
    renderer_->SetWorldPoint(world.x(), world.y(), world.z(), 1.0);
    renderer_->WorldToDisplay();
    double d[3];
    renderer_->GetDisplayPoint(d);
    const qreal dpr = view_->devicePixelRatioF();
    const int* sz = view_->renderWindow()->GetSize();
    return QPoint(int(std::lround(d[0] / dpr)), int(std::lround((sz[1] - 1 - d[1]) / dpr)));
}

} // namespace gf::ui
