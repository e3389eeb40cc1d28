// The physics trial replay in the 3D view: the object's actor moved to each recorded pose, the
// fingertips (cubes; for vacuum a cup) at their recorded poses and, while gravity acts, an arrow
// along gravity from the centre of mass. It owns only the replay's own actors and the object's
// pose; Scene3D hides its other actors while a replay is shown.
#pragma once

#include "core/physics/Physics.h"
#include "core/pipeline/ObjectSession.h"

#include <vtkSmartPointer.h>

#include <string>
#include <vector>

class vtkActor;
class vtkRenderer;

namespace gf::ui {

class TrialReplay {
public:
    explicit TrialReplay(vtkRenderer* renderer);
    ~TrialReplay();
    TrialReplay(const TrialReplay&) = delete;
    TrialReplay& operator=(const TrialReplay&) = delete;

    /// Show one frame: `mesh` (the object's actor) takes `frame.object`, the fingertips (cubes
    /// of `fingerSize`, or a cup of `cupRadius` for vacuum) their poses; the gravity arrow,
    /// scaled to half of `object`'s size, shows while gravity is on.
    void show(const TrialFrame& frame, const std::string& gripper, double fingerSize,
              double cupRadius, const Vec3& gravity, vtkActor* mesh, const PreparedObject* object);
    /// Remove the replay's actors and put `mesh` back at rest.
    void end(vtkActor* mesh);
    bool active() const { return active_; }
    const std::vector<vtkSmartPointer<vtkActor>>& fingers() const { return fingers_; }
    bool gravityArrowVisible() const;

private:
    vtkRenderer* renderer_;
    bool active_ = false;
    std::vector<vtkSmartPointer<vtkActor>> fingers_;
    vtkSmartPointer<vtkActor> gravityArrow_;
};

} // namespace gf::ui
