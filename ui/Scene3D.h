// The 3D scene of the inspector: VTK actors built from the core's results (mesh, samples,
// candidates, rejected pairs or samples, the selected candidate's gripper, camera frustums, a
// view's point cloud). It only converts core data into VTK data; every position comes from core.
// Candidates are drawn by their contacts: one (a cup) as a tick along its axis as long as the
// gripper's cup radius, two as the segment p1 p2, three as their triangle. The selected one is
// drawn as its gripper through the gripper-view registry in Scene3D.cpp: the jaws; the cup with
// its lip, its ring rays and hits and its fitted plane (VacuumGripper::cupPose, the filters' own
// code); three fingers and a palm (threeFingerHand); any other gripper from the hand it gives the
// physics (Gripper::physicsHand: fingertip cubes or the cup), never as a built-in gripper with
// the same number of contacts.
#pragma once

#include "core/grippers/VacuumGripper.h"
#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <QObject>
#include <QPoint>
#include <QString>

#include <vtkSmartPointer.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

class vtkActor;
class vtkActor2D;
class vtkScalarBarActor;
class vtkLegendBoxActor;
class vtkLookupTable;
class vtkCellPicker;
class vtkPolyData;

namespace gf::ui {

class VtkView;

/// The value a candidate is coloured and histogrammed by: a metric, or "width" / "".
double candidateValue(const GraspCandidate& c, const std::string& metric);

class Scene3D : public QObject {
    Q_OBJECT
public:
    enum class MeshStyle { Solid, Transparent, Wireframe };

    explicit Scene3D(VtkView* view, QObject* parent = nullptr);
    ~Scene3D() override;

    /// Show one object's results (null pointers clear). Resets the camera when the mesh changes.
    void setObject(std::shared_ptr<const PreparedObject> prepared,
                   std::shared_ptr<const SampleSet> samples,
                   std::shared_ptr<const SelectionResult> selection, const Config& cfg);
    void setCameras(const std::vector<CameraPose>& poses, const Config& cfg);
    /// The chosen camera (highlighted frustum); -1 none.
    void setActiveCamera(int index);
    /// Point cloud of a view in the 3D view (null hides it).
    void setPointCloud(std::shared_ptr<const ViewResult> view, const Config& cfg, bool noisy);

    void setMeshStyle(MeshStyle s);
    void setShowSamples(bool on);
    void setColorSamplesByCurvature(bool on);
    void setShowRejected(bool on);
    void setShowCameras(bool on);
    /// Metric colouring the candidates ("" = width).
    void setColorMetric(const std::string& metric);
    /// Highlight candidate `id` and draw its gripper (jaws, cup or three fingers); -1 clears.
    void setSelected(CandidateId id);
    CandidateId selected() const { return selected_; }

    /// The kept candidate under a widget position (device-independent pixels), or -1.
    CandidateId pick(QPoint pos) const;
    /// Widget position of a world point (tests: click on a candidate).
    QPoint project(const Vec3& world) const;

    int shownCandidates() const { return shownCandidates_; }
    int shownRejected() const { return shownRejected_; }
    /// Actors of the drawn gripper (0 when nothing is selected).
    int gripperParts() const { return int(gripper_.size()); }
    /// Roles of the drawn gripper's actors: parallel jaw "finger0", "finger1", "palm", "wrist";
    /// vacuum "cup_body", "cup_lip", "ring_rays", "ring_hits" and "seal_plane" (when a plane was
    /// fitted); three-finger "finger0".."finger2", "palm", "wrist".
    std::vector<std::string> gripperRoles() const;
    /// The actor of a role, or null when it is not drawn.
    vtkActor* gripperActor(const std::string& role) const;
    /// The selected vacuum candidate's cup as drawn (null unless a cup is drawn).
    const CupPose* selectedCup() const { return cup_ ? &*cup_ : nullptr; }
    /// Milliseconds the last cup analysis took on the GUI thread (-1 before the first).
    double lastCupMs() const { return cupMs_; }
    int frustums() const { return int(frustums_.size()); }
    /// Points of the shown point cloud (0 when hidden).
    int cloudPoints() const;
    bool legendVisible() const;
    /// Max rejected lines drawn (deterministic stride subsample above it).
    static constexpr int kMaxRejected = 20000;

    /// Physics trial replay (issue 4): draw the object moved to `frame.object` with the
    /// fingertips (cubes of `fingerSize`; for vacuum a cup of `cupRadius`) at their recorded
    /// poses and, while gravity acts, an arrow along `gravity` from the centre of mass.
    /// Candidates, samples, rejections, the gripper and the point cloud are hidden meanwhile.
    void showTrialFrame(const TrialFrame& frame, const std::string& gripper, double fingerSize,
                        double cupRadius, const Vec3& gravity);
    /// Leave the replay: the object back at rest, everything else shown again.
    void endTrialReplay();
    bool replaying() const { return replaying_; }
    /// The object's actor (its user matrix is the replayed pose).
    vtkActor* meshActor() const;
    /// Fingertip actors of the replay (empty outside it).
    const std::vector<vtkSmartPointer<vtkActor>>& trialFingers() const { return trialFingers_; }
    bool gravityArrowVisible() const;

    void render();
    /// Frame the object (not the camera frustums).
    void resetCamera();

private:
    void rebuildCandidates();
    void rebuildSamples();
    void rebuildRejected();
    void rebuildGripper();
    void drawParallelJaw(const GraspCandidate& c);
    void drawCup(const GraspCandidate& c);
    void drawThreeFinger(const GraspCandidate& c);
    /// The selected candidate of a gripper without a view of its own, from its PhysicsHand.
    void drawHand(const GraspCandidate& c);
    /// Drawn length of a one-contact candidate's tick: its gripper's cup radius.
    double tickLength() const;
    vtkActor* addGripperActor(const std::string& role, vtkPolyData* pd);
    /// A box of `size` (along x, y, z) centred at `center` in the frame (x, y, z).
    vtkActor* addBox(const std::string& role, const Vec3& x, const Vec3& y, const Vec3& z,
                     const Vec3& center, const Vec3& size);

    VtkView* view_;
    std::shared_ptr<const PreparedObject> prepared_;
    std::shared_ptr<const SampleSet> samples_;
    std::shared_ptr<const SelectionResult> selection_;
    Config cfg_;
    std::string metric_;
    CandidateId selected_ = -1;
    int activeCamera_ = -1;
    bool showRejected_ = false, showSamples_ = true, curvatureColors_ = false, showCameras_ = true;
    int shownCandidates_ = 0, shownRejected_ = 0;
    const void* lastMesh_ = nullptr;

    vtkSmartPointer<vtkActor> mesh_, samplesActor_, lines_, contacts_, rejected_, highlight_;
    std::vector<std::pair<std::string, vtkSmartPointer<vtkActor>>> gripper_;
    std::vector<vtkSmartPointer<vtkActor>> frustums_;
    std::vector<CandidateId> cellCandidate_; ///< candidate id of each cell of lines_ (picking)
    std::optional<CupPose> cup_;
    double cupMs_ = -1;
    vtkSmartPointer<vtkActor> cloud_;
    bool replaying_ = false;
    std::vector<std::pair<vtkActor*, bool>> hiddenForReplay_; ///< actor, visibility before
    std::vector<vtkSmartPointer<vtkActor>> trialFingers_;
    vtkSmartPointer<vtkActor> gravityArrow_;
    vtkSmartPointer<vtkScalarBarActor> scalarBar_;
    vtkSmartPointer<vtkLegendBoxActor> legend_;
    vtkSmartPointer<vtkLookupTable> metricLut_, curvatureLut_, filterLut_;
    vtkSmartPointer<vtkCellPicker> picker_;
};

} // namespace gf::ui
