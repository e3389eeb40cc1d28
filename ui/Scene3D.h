// The 3D scene of the inspector: the scene state (object, samples, selection, filter, selected
// candidate) and its generic VTK actors: the mesh, samples, candidates, rejected pairs or
// samples, camera frustums, a view's point cloud, the colour bar and the rejection legend. It
// only converts core data into VTK data; every position comes from the core. Candidates are
// drawn by their contacts: a vacuum cup (1) as a tick along its axis, a pair (2) as the segment
// p1 p2, a triple (3) as its triangle. The selected candidate's gripper is drawn by
// GripperDrawing and a physics trial replay by TrialReplay.
//
// Layout of the view: the colour bar has its own strip at the right edge (a second renderer),
// sized to its labels and title, so it never covers the object or a gripper and its labels are
// never cut off; the legend of rejections sits at the top left in white text on a dark box.
//
// Switching objects is incremental: each object's mesh actor is kept (with its GPU buffers)
// while the object is open, so coming back to an object uploads nothing.
#pragma once

#include "core/grippers/VacuumGripper.h"
#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <QObject>
#include <QPoint>
#include <QRect>
#include <QString>

#include <vtkSmartPointer.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

class vtkActor;
class vtkActor2D;
class vtkCallbackCommand;
class vtkCellPicker;
class vtkLookupTable;
class vtkObject;
class vtkPolyData;
class vtkProperty;
class vtkRenderer;
class vtkTextActor;

namespace gf::ui {

class VtkView;
class GripperDrawing;
class TrialReplay;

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
    /// Draw only the candidates whose ids are listed (sorted; the candidate table's filter);
    /// nullopt draws all.
    void setShownCandidates(std::optional<std::vector<CandidateId>> ids);
    /// Pruned candidates (status "pruned") are drawn grey and thin, or not at all when hidden.
    void setHidePruned(bool hide);
    bool hidePruned() const { return hidePruned_; }
    /// Candidates drawn over the others in the preview colour (a rule's matches before it is
    /// applied); empty clears.
    void setHighlighted(std::vector<long long> ids);
    int highlightedCandidates() const { return highlightedCount_; }
    int prunedShown() const { return prunedShown_; }
    /// Ids of the drawn candidates whose contacts all project into a widget rectangle
    /// (device-independent pixels): the rubber-band selection.
    std::vector<long long> candidatesInRect(const QRect& rect) const;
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
    int gripperParts() const;
    /// Roles of the drawn gripper's actors: parallel jaw "finger0", "finger1", "palm", "wrist";
    /// vacuum "cup_body", "cup_lip", "ring_rays", "ring_hits" and "seal_plane" (when a plane was
    /// fitted); three-finger "finger0".."finger2", "palm", "wrist".
    std::vector<std::string> gripperRoles() const;
    /// The actor of a role, or null when it is not drawn.
    vtkActor* gripperActor(const std::string& role) const;
    /// World bounds of the drawn gripper; false when none is drawn.
    bool gripperBounds(double b[6]) const;
    /// The selected vacuum candidate's cup as drawn (null unless a cup is drawn).
    const CupPose* selectedCup() const;
    /// Milliseconds the last cup analysis took on the GUI thread (-1 before the first).
    double lastCupMs() const;
    /// Number of camera frustums drawn.
    int frustums() const { return frustumCount_; }
    /// Points of the shown point cloud (0 when hidden).
    int cloudPoints() const;
    bool legendVisible() const;
    bool colorBarVisible() const;
    /// Widget rectangles (device-independent pixels, top-left origin) of the 3D area, of the
    /// colour bar strip (empty when hidden) and of the legend box (empty when hidden), as laid
    /// out by the last frame.
    QRect sceneRect() const;
    QRect colorBarRect() const;
    QRect legendRect() const;
    /// Legend entry texts, top to bottom.
    std::vector<std::string> legendEntries() const;
    /// Font size (device-independent pixels) of the legend and colour bar text.
    int overlayFontSize() const;
    /// Max rejected lines drawn (deterministic stride subsample above it).
    static constexpr int kMaxRejected = 20000;

    /// Physics trial replay: draw the object moved to `frame.object` with the fingertips at
    /// their recorded poses (TrialReplay). Candidates, samples, rejections, the gripper, the
    /// frustums and the point cloud are hidden meanwhile.
    void showTrialFrame(const TrialFrame& frame, const std::string& gripper, double fingerSize,
                        double cupRadius, const Vec3& gravity);
    /// Leave the replay: the object back at rest, everything else shown again.
    void endTrialReplay();
    bool replaying() const;
    /// The current object's actor (its user matrix is the replayed pose).
    vtkActor* meshActor() const;
    /// Fingertip actors of the replay (empty outside it).
    const std::vector<vtkSmartPointer<vtkActor>>& trialFingers() const;
    bool gravityArrowVisible() const;

    void render();
    /// Frame the object (not the camera frustums).
    void resetCamera();
    /// Frame the selected candidate and its gripper, keeping the viewing direction; the object
    /// when nothing is selected.
    void frameSelected();

private:
    void rebuildCandidates();
    void rebuildSamples();
    void rebuildRejected();
    void rebuildGripper();
    void rebuildFrustums();
    void applyVisibility();
    /// Place the colour bar strip, its labels and the legend for the current window size
    /// (before every frame).
    void layoutOverlays();
    static void onStartRender(vtkObject*, unsigned long, void* clientData, void*);
    bool shown(CandidateId id) const;
    /// Drawn length of a one-contact candidate's tick: its gripper's cup radius.
    double tickLength() const;

    VtkView* view_;
    vtkRenderer* renderer_;                 ///< the 3D scene
    vtkSmartPointer<vtkRenderer> barStrip_; ///< the colour bar's strip
    std::shared_ptr<const PreparedObject> prepared_;
    std::shared_ptr<const SampleSet> samples_;
    std::shared_ptr<const SelectionResult> selection_;
    Config cfg_;
    std::string metric_;
    std::optional<std::vector<CandidateId>> shownIds_;
    CandidateId selected_ = -1;
    int activeCamera_ = -1;
    bool showRejected_ = false, showSamples_ = true, curvatureColors_ = false, showCameras_ = true;
    bool hidePruned_ = false;
    std::vector<long long> highlighted_; ///< sorted
    int highlightedCount_ = 0, prunedShown_ = 0;
    int shownCandidates_ = 0, shownRejected_ = 0, frustumCount_ = 0;
    std::vector<CameraPose> poses_;
    Config::camera_t camera_{};

    struct MeshEntry {
        std::weak_ptr<const PreparedObject> owner;
        vtkSmartPointer<vtkActor> actor;
    };
    std::map<const PreparedObject*, MeshEntry> meshes_; ///< one actor per open object
    vtkSmartPointer<vtkActor> mesh_;                    ///< the current object's
    vtkSmartPointer<vtkActor> placeholder_;             ///< empty, while no object is shown
    vtkSmartPointer<vtkProperty> meshProperty_;         ///< shared by every mesh actor
    vtkSmartPointer<vtkActor> samplesActor_, lines_, contacts_, rejected_, highlight_, cloud_,
        frustums_, activeFrustum_, preview_;
    std::vector<CandidateId> cellCandidate_; ///< candidate id of each cell of lines_ (picking)
    std::unique_ptr<GripperDrawing> gripper_;
    std::unique_ptr<TrialReplay> replay_;
    vtkSmartPointer<vtkLookupTable> metricLut_, curvatureLut_, filterLut_;
    vtkSmartPointer<vtkCellPicker> picker_;

    // Colour bar (in barStrip_): a quad strip coloured through metricLut_, tick labels, title.
    vtkSmartPointer<vtkActor2D> bar_, barTicks_;
    std::vector<vtkSmartPointer<vtkTextActor>> barLabels_;
    vtkSmartPointer<vtkTextActor> barTitle_;
    bool barVisible_ = false;
    double barLo_ = 0, barHi_ = 1;
    // Legend of rejections (in renderer_): a dark box, a colour swatch and a white line each.
    vtkSmartPointer<vtkActor2D> legendBox_, legendSwatches_;
    std::vector<vtkSmartPointer<vtkTextActor>> legendText_;
    bool legendVisible_ = false;
    vtkSmartPointer<vtkCallbackCommand> layoutCallback_;
    QRect sceneRect_, barRect_, legendRect_;
    std::string layoutKey_; ///< what the overlays were last laid out for
};

} // namespace gf::ui
