// The selected candidate drawn as its gripper in the 3D view: the parallel jaw and the three-finger
// hand as their body (Gripper::body(): the finger boxes, palm and wrist the selection sweeps and
// the physics simulates) at the grasp pose; the vacuum cup with its lip, ring rays and hits and
// fitted seal plane (VacuumGripper::cupPose, the filters' own code). Any other gripper is drawn
// from its body, or without one from its Gripper::physicsHand() (fingertip boxes or the cup).
// The drawing is chosen by the selection's gripper name, never by the number of contacts. Each
// gripper's drawing is one function of the .cpp that adds named parts ("roles") through this
// class; Scene3D owns one GripperDrawing and knows nothing gripper-specific.
#pragma once

#include "core/grippers/VacuumGripper.h"
#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <vtkSmartPointer.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

class vtkActor;
class vtkPolyData;
class vtkRenderer;

namespace gf::ui {

class GripperDrawing {
public:
    /// The grippers' colour (jaws, cup, fingers; also the replay's fingertips).
    static constexpr double kColor[3] = {0.40, 0.52, 0.78};

    explicit GripperDrawing(vtkRenderer* renderer);
    ~GripperDrawing();
    GripperDrawing(const GripperDrawing&) = delete;
    GripperDrawing& operator=(const GripperDrawing&) = delete;

    /// Remove every part.
    void clear();
    /// Draw `c` as `gripper`'s hand on `object` under `cfg` (replacing what was drawn): its own
    /// drawing, or for a gripper without one the hand it gives the physics. False when nothing
    /// could be drawn (an unknown gripper, or no usable hand).
    bool draw(const std::string& gripper, const GraspCandidate& c, const PreparedObject& object,
              const Config& cfg);
    /// Grippers that have a drawing of their own.
    static std::vector<std::string> drawnGrippers();

    void setVisible(bool on);
    int parts() const { return int(parts_.size()); }
    std::vector<std::string> roles() const;
    /// The actor of a role, or null when it is not drawn.
    vtkActor* actor(const std::string& role) const;
    /// World bounds of every drawn part (xmin, xmax, ymin, ...); false when nothing is drawn.
    bool bounds(double b[6]) const;
    /// The points of every drawn part in world coordinates (for framing: the bounds of a tilted
    /// part are much larger than the part).
    std::vector<Vec3> worldPoints() const;

    /// The drawn cup (vacuum only).
    const CupPose* cup() const { return cup_ ? &*cup_ : nullptr; }
    /// Milliseconds the last cup analysis took on the GUI thread (-1 before the first).
    double lastCupMs() const { return cupMs_; }

    // The pieces a gripper's drawing function uses.
    /// A part from polydata in world coordinates.
    vtkActor* add(const std::string& role, vtkPolyData* pd);
    /// A translucent closed cylinder of `radius` from `from` to `to`.
    vtkActor* addCylinder(const std::string& role, const Vec3& from, const Vec3& to, double radius);
    /// A translucent box of `size` (along x, y, z) centred at `center` in the frame (x, y, z).
    vtkActor* addBox(const std::string& role, const Vec3& x, const Vec3& y, const Vec3& z,
                     const Vec3& center, const Vec3& size);
    void setCup(const CupPose& cup, double ms) {
        cup_ = cup;
        cupMs_ = ms;
    }

private:
    vtkRenderer* renderer_;
    std::vector<std::pair<std::string, vtkSmartPointer<vtkActor>>> parts_;
    std::optional<CupPose> cup_;
    double cupMs_ = -1;
    bool visible_ = true;
};

} // namespace gf::ui
