// A VTK 3D view inside a Qt6 QOpenGLWidget, through vtkGenericOpenGLRenderWindow (Debian's VTK Qt
// module is built against Qt5, so we embed VTK ourselves; the sequence follows VTK 9.1's own
// QVTKOpenGLNativeWidget, see docs/STACK.md, "VTK 9.1 + Qt6"). All VTK calls happen on
// the GUI thread. It paints only when asked (a changed scene, the mouse): idle means no renders.
#pragma once

#include <QOpenGLWidget>
#include <QPoint>

#include <vtkNew.h>
#include <vtkSmartPointer.h>

class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkRenderer;
class vtkInteractorStyleTrackballCamera;
class vtkCallbackCommand;
class vtkObject;

namespace gf::ui {

class VtkView : public QOpenGLWidget {
    Q_OBJECT
public:
    explicit VtkView(QWidget* parent = nullptr);
    ~VtkView() override;

    vtkRenderer* renderer() const;
    vtkGenericOpenGLRenderWindow* renderWindow() const;
    /// Fit the camera to the visible props.
    void resetView();
    /// Number of completed paintGL() calls (tests and timing).
    int frames() const { return frames_; }

signals:
    /// A left click without drag, in widget pixels (top-left origin, device-independent).
    void clicked(QPoint pos);
    /// Emitted at the end of every paintGL (after VTK drew).
    void rendered();
    /// The user pressed R (reset view); the owner frames what matters.
    void resetRequested();

protected:
    void initializeGL() override;
    void paintGL() override;
    void resizeGL(int w, int h) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;
    void enterEvent(QEnterEvent* e) override;
    void leaveEvent(QEvent* e) override;

private:
    static void onVtkEvent(vtkObject* caller, unsigned long eventId, void* clientData,
                           void* callData);
    void setEventPosition(const QPointF& p, Qt::KeyboardModifiers mods);

    vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
    vtkSmartPointer<vtkRenderer> renderer_;
    vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
    vtkSmartPointer<vtkInteractorStyleTrackballCamera> style_;
    vtkSmartPointer<vtkCallbackCommand> callback_;
    QPoint pressPos_;
    bool pressed_ = false;
    bool painting_ = false; ///< inside paintGL's Render()
    int frames_ = 0;
};

} // namespace gf::ui
