#include "ui/TrialReplay.h"

#include "core/grippers/Gripper.h"
#include "ui/GripperDrawing.h"
#include "ui/VtkGeometry.h"

#include <vtkActor.h>
#include <vtkArrowSource.h>
#include <vtkCylinderSource.h>
#include <vtkMatrix4x4.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

namespace gf::ui {

namespace {

/// The cup of the replay: a disk of the lip's radius behind the contact, along the frame's x.
vtkSmartPointer<vtkPolyData> replayCup(double cupRadius) {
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
    return pd;
}

} // namespace

TrialReplay::TrialReplay(vtkRenderer* renderer) : renderer_(renderer) {}

TrialReplay::~TrialReplay() {
    for (auto& a : fingers_)
        renderer_->RemoveActor(a);
    if (gravityArrow_)
        renderer_->RemoveActor(gravityArrow_);
}

void TrialReplay::show(const TrialFrame& frame, const std::string& gripper, double fingerSize,
                       double cupRadius, const Vec3& gravity, vtkActor* mesh,
                       const PreparedObject* object) {
    active_ = true;
    const Gripper* g = findGripper(gripper);
    const bool suction = g && g->contactModel().kind == ContactKind::Suction;
    if (fingers_.size() != frame.fingers.size()) {
        for (auto& a : fingers_)
            renderer_->RemoveActor(a);
        fingers_.clear();
        for (std::size_t i = 0; i < frame.fingers.size(); ++i) {
            auto a = makeActor();
            mapperOf(a)->SetInputData(suction ? replayCup(cupRadius)
                                              : box(Vec3(fingerSize, fingerSize, fingerSize)));
            a->PickableOff();
            a->GetProperty()->SetColor(GripperDrawing::kColor[0], GripperDrawing::kColor[1],
                                       GripperDrawing::kColor[2]);
            renderer_->AddActor(a);
            fingers_.push_back(a);
        }
    }
    for (std::size_t i = 0; i < frame.fingers.size(); ++i)
        fingers_[i]->SetUserMatrix(toVtk(frame.fingers[i].matrix()));
    mesh->SetUserMatrix(toVtk(frame.object.matrix()));

    if (!gravityArrow_) {
        auto arrow = vtkSmartPointer<vtkArrowSource>::New();
        arrow->SetTipResolution(24);
        arrow->SetShaftResolution(24);
        arrow->Update();
        gravityArrow_ = makeActor();
        mapperOf(gravityArrow_)->SetInputData(arrow->GetOutput());
        gravityArrow_->PickableOff();
        gravityArrow_->GetProperty()->SetColor(0.85, 0.15, 0.1);
        renderer_->AddActor(gravityArrow_);
    }
    gravityArrow_->SetVisibility(frame.gravityOn && gravity.norm() > 0);
    if (object && gravity.norm() > 0) {
        // vtkArrowSource points along +x from the origin, length 1: scale to half the object.
        const Vec3 lo = object->mesh.mesh.bboxMin(), hi = object->mesh.mesh.bboxMax();
        const double len = 0.5 * (hi - lo).maxCoeff();
        const Vec3 x = gravity.normalized();
        const Vec3 y = anyPerpendicular(x), z = x.cross(y);
        Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
        t.block<3, 1>(0, 0) = x * len;
        t.block<3, 1>(0, 1) = y * len;
        t.block<3, 1>(0, 2) = z * len;
        t.block<3, 1>(0, 3) = frame.object * object->mesh.mass.com;
        gravityArrow_->SetUserMatrix(toVtk(t));
    }
}

void TrialReplay::end(vtkActor* mesh) {
    if (!active_)
        return;
    active_ = false;
    for (auto& a : fingers_)
        renderer_->RemoveActor(a);
    fingers_.clear();
    if (gravityArrow_)
        gravityArrow_->VisibilityOff();
    mesh->SetUserMatrix(nullptr);
}

bool TrialReplay::gravityArrowVisible() const {
    return active_ && gravityArrow_ && gravityArrow_->GetVisibility();
}

} // namespace gf::ui
