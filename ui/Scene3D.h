// The 3D scene of the inspector: VTK actors built from the core's results (mesh, samples,
// candidates, rejected pairs, the selected candidate's gripper, camera frustums, a view's point
// cloud). It only converts core data into VTK data; every position comes from core.
#pragma once

#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <QObject>
#include <QPoint>
#include <QString>

#include <vtkSmartPointer.h>

#include <memory>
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
    /// Highlight candidate `id` and draw the gripper at its approach; -1 clears.
    void setSelected(int id);
    int selected() const { return selected_; }

    /// The kept candidate under a widget position (device-independent pixels), or -1.
    int pick(QPoint pos) const;
    /// Widget position of a world point (tests: click on a candidate).
    QPoint project(const Vec3& world) const;

    int shownCandidates() const { return shownCandidates_; }
    int shownRejected() const { return shownRejected_; }
    /// Boxes of the drawn gripper (0 when nothing is selected).
    int gripperParts() const { return int(gripper_.size()); }
    int frustums() const { return int(frustums_.size()); }
    /// Points of the shown point cloud (0 when hidden).
    int cloudPoints() const;
    bool legendVisible() const;
    /// Max rejected lines drawn (deterministic stride subsample above it).
    static constexpr int kMaxRejected = 20000;

    void render();
    /// Frame the object (not the camera frustums).
    void resetCamera();

private:
    void rebuildCandidates();
    void rebuildSamples();
    void rebuildRejected();
    void rebuildGripper();

    VtkView* view_;
    std::shared_ptr<const PreparedObject> prepared_;
    std::shared_ptr<const SampleSet> samples_;
    std::shared_ptr<const SelectionResult> selection_;
    Config cfg_;
    std::string metric_;
    int selected_ = -1;
    int activeCamera_ = -1;
    bool showRejected_ = false, showSamples_ = true, curvatureColors_ = false, showCameras_ = true;
    int shownCandidates_ = 0, shownRejected_ = 0;
    const void* lastMesh_ = nullptr;

    vtkSmartPointer<vtkActor> mesh_, samplesActor_, lines_, contacts_, rejected_, highlight_;
    std::vector<vtkSmartPointer<vtkActor>> gripper_, frustums_;
    vtkSmartPointer<vtkActor> cloud_;
    vtkSmartPointer<vtkScalarBarActor> scalarBar_;
    vtkSmartPointer<vtkLegendBoxActor> legend_;
    vtkSmartPointer<vtkLookupTable> metricLut_, curvatureLut_, filterLut_;
    vtkSmartPointer<vtkCellPicker> picker_;
};

} // namespace gf::ui
