#include "ui/GripperDrawing.h"

#include "core/common/Error.h"
#include "core/grippers/Gripper.h"
#include "ui/VtkGeometry.h"

#include <vtkActor.h>
#include <vtkCellData.h>
#include <vtkMath.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>

namespace gf::ui {

namespace {

using DrawFn = std::function<void(GripperDrawing&, const GraspCandidate&, const PreparedObject&,
                                  const Config&)>;

void setGripperColor(vtkActor* a, double opacity) {
    a->GetProperty()->SetColor(GripperDrawing::kColor[0], GripperDrawing::kColor[1],
                               GripperDrawing::kColor[2]);
    a->GetProperty()->SetOpacity(opacity);
}

/// A gripper's body (Gripper::body(), the shapes the selection sweeps and the physics simulates)
/// at the grasp pose: each part one actor named by its role, placed by pose(c).
void drawBody(GripperDrawing& d, const Gripper& g, const GripperBody& body,
              const GraspCandidate& c) {
    const Isometry T = g.pose(c);
    for (const BodyPart& p : body.parts) {
        const Isometry f = T * p.pose;
        const Mat3 r = f.linear();
        if (p.shape == BodyShape::Box) {
            d.addBox(p.role, r.col(0), r.col(1), r.col(2), f.translation(), p.size);
        } else {
            const Vec3 half = r.col(2) * (0.5 * p.size.z());
            d.addCylinder(p.role, f.translation() - half, f.translation() + half, p.size.x());
        }
    }
}

void drawParallelJaw(GripperDrawing& d, const GraspCandidate& c, const PreparedObject&,
                     const Config& cfg) {
    if (c.contacts.size() != 2)
        return;
    const Gripper* g = findGripper("parallel_jaw");
    try {
        drawBody(d, *g, g->body(c, cfg), c);
    } catch (const Error&) {
        return; // bad parameters: the selection failed with the same message
    }
}

void drawCup(GripperDrawing& d, const GraspCandidate& c, const PreparedObject& object,
             const Config& cfg) {
    if (c.contacts.size() != 1 || c.normals.empty() || !object.scene)
        return;
    // The cup as the filters saw it: the same ring rays, hits and plane fit (core), measured
    // here on selection (2 x ring_samples + 2 rays).
    const auto t0 = std::chrono::steady_clock::now();
    CupPose cup;
    try {
        cup = VacuumGripper::cupPose(c, *object.scene, cfg);
    } catch (const Error&) {
        return; // bad parameters: the selection failed with the same message
    }
    d.setCup(
        cup,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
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
    setGripperColor(d.add("cup_body", tube(axisPts, radii, 48, false)), 0.35);

    vtkActor* lip = d.add("cup_lip", regularPolygon(cup.lipCenter, cup.axis, r, 96, false));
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
    vtkActor* rayActor = d.add("ring_rays", rayData);
    rayActor->GetProperty()->SetLineWidth(2);
    mapperOf(rayActor)->SetColorModeToDirectScalars();
    mapperOf(rayActor)->SetScalarModeToUseCellData();
    auto hitData = pointCloud(A.ringHits);
    hitData->GetPointData()->SetScalars(hitColors(ok));
    vtkActor* hits = d.add("ring_hits", hitData);
    hits->GetProperty()->SetPointSize(8);
    hits->GetProperty()->RenderPointsAsSpheresOn();
    mapperOf(hits)->SetColorModeToDirectScalars();
    mapperOf(hits)->SetScalarModeToUsePointData();

    // The least-squares plane of the ring hits, a translucent disk a little wider than the lip.
    if (A.fitted) {
        vtkActor* plane =
            d.add("seal_plane", regularPolygon(A.planePoint, A.planeNormal, 1.4 * r, 96, true));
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

void drawThreeFinger(GripperDrawing& d, const GraspCandidate& c, const PreparedObject&,
                     const Config& cfg) {
    if (c.contacts.size() != 3)
        return;
    const Gripper* g = findGripper("three_finger");
    try {
        drawBody(d, *g, g->body(c, cfg), c);
    } catch (const Error&) {
        return;
    }
}

/// A gripper without a drawing of its own: its body when it has one, else what it tells the
/// physics (its hand): each fingertip a box at its start pose (x = closing direction), or the cup
/// as a flat box of its lip's diameter on the contact; never as a built-in gripper with the same
/// number of contacts.
void drawHand(GripperDrawing& d, const Gripper& g, const GraspCandidate& c, const Config& cfg) {
    try {
        const GripperBody body = g.body(c, cfg);
        if (!body.empty()) {
            drawBody(d, g, body, c);
            return;
        }
    } catch (const Error&) {
        return;
    }
    PhysicsHand hand;
    try {
        hand = g.physicsHand(c, cfg);
    } catch (const Error&) {
        return; // bad parameters: the selection failed with the same message
    }
    for (std::size_t i = 0; i < hand.fingers.size(); ++i) {
        const PhysicsFingertip& f = hand.fingers[i];
        const Mat3 r = f.start.linear();
        d.addBox("finger" + std::to_string(i), r.col(0), r.col(1), r.col(2), f.start.translation(),
                 f.extent);
    }
    if (hand.cup) {
        const Mat3 r = hand.cup->attach.linear();
        const double dia = 2 * hand.cup->cup.radius;
        d.addBox("cup_body", r.col(0), r.col(1), r.col(2),
                 hand.cup->contact - r.col(0) * (0.05 * dia), {0.1 * dia, dia, dia});
    }
}

/// Gripper name -> its drawing.
const std::map<std::string, DrawFn>& drawings() {
    static const std::map<std::string, DrawFn> d = {
        {"parallel_jaw", drawParallelJaw}, {"vacuum", drawCup}, {"three_finger", drawThreeFinger}};
    return d;
}

} // namespace

GripperDrawing::GripperDrawing(vtkRenderer* renderer) : renderer_(renderer) {}

GripperDrawing::~GripperDrawing() {
    clear();
}

void GripperDrawing::clear() {
    for (auto& [role, a] : parts_)
        renderer_->RemoveActor(a);
    parts_.clear();
    cup_.reset();
}

bool GripperDrawing::draw(const std::string& gripper, const GraspCandidate& c,
                          const PreparedObject& object, const Config& cfg) {
    clear();
    auto it = drawings().find(gripper);
    if (it != drawings().end()) {
        it->second(*this, c, object, cfg);
        return true;
    }
    if (const Gripper* g = findGripper(gripper)) {
        drawHand(*this, *g, c, cfg);
        return !parts_.empty();
    }
    return false;
}

std::vector<std::string> GripperDrawing::drawnGrippers() {
    std::vector<std::string> out;
    for (const auto& [name, fn] : drawings())
        out.push_back(name);
    return out;
}

void GripperDrawing::setVisible(bool on) {
    visible_ = on;
    for (auto& [role, a] : parts_)
        a->SetVisibility(on);
}

std::vector<std::string> GripperDrawing::roles() const {
    std::vector<std::string> r;
    for (const auto& [role, a] : parts_)
        r.push_back(role);
    return r;
}

vtkActor* GripperDrawing::actor(const std::string& role) const {
    for (const auto& [name, a] : parts_)
        if (name == role)
            return a;
    return nullptr;
}

bool GripperDrawing::bounds(double b[6]) const {
    vtkMath::UninitializeBounds(b);
    bool any = false;
    for (const auto& [role, a] : parts_) {
        const double* ab = a->GetBounds();
        if (!ab || !vtkMath::AreBoundsInitialized(ab))
            continue;
        for (int k = 0; k < 3; ++k) {
            b[2 * k] = any ? std::min(b[2 * k], ab[2 * k]) : ab[2 * k];
            b[2 * k + 1] = any ? std::max(b[2 * k + 1], ab[2 * k + 1]) : ab[2 * k + 1];
        }
        any = true;
    }
    return any;
}

std::vector<Vec3> GripperDrawing::worldPoints() const {
    std::vector<Vec3> out;
    for (const auto& [role, a] : parts_) {
        vtkPolyData* pd = mapperOf(a)->GetInput();
        if (!pd || !pd->GetPoints())
            continue;
        auto m = vtkSmartPointer<vtkMatrix4x4>::New();
        a->GetMatrix(m); // user matrix and position
        for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
            double p[4] = {0, 0, 0, 1}, q[4];
            pd->GetPoint(i, p);
            m->MultiplyPoint(p, q);
            out.emplace_back(q[0], q[1], q[2]);
        }
    }
    return out;
}

vtkActor* GripperDrawing::add(const std::string& role, vtkPolyData* pd) {
    auto a = makeActor();
    mapperOf(a)->SetInputData(pd);
    a->PickableOff();
    a->SetVisibility(visible_);
    renderer_->AddActor(a);
    parts_.emplace_back(role, a);
    return a;
}

vtkActor* GripperDrawing::addCylinder(const std::string& role, const Vec3& from, const Vec3& to,
                                      double radius) {
    vtkActor* a = add(role, tube({from, to}, {radius, radius}, 32, true));
    setGripperColor(a, 0.6);
    return a;
}

vtkActor* GripperDrawing::addBox(const std::string& role, const Vec3& x, const Vec3& y,
                                 const Vec3& z, const Vec3& center, const Vec3& size) {
    vtkActor* a = add(role, box(size));
    Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
    f.block<3, 1>(0, 0) = x;
    f.block<3, 1>(0, 1) = y;
    f.block<3, 1>(0, 2) = z;
    f.block<3, 1>(0, 3) = center;
    a->SetUserMatrix(toVtk(f));
    setGripperColor(a, 0.6);
    return a;
}

} // namespace gf::ui
