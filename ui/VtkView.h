// A VTK 3D view in the Qt6 widget window, through vtkGenericOpenGLRenderWindow (Debian's VTK Qt
// module is built against Qt5, so we embed VTK ourselves; the sequence follows VTK 9.1's own
// QVTKOpenGLNativeWidget, see docs/STACK.md, "VTK 9.1 + Qt6"). All VTK calls happen on
// the GUI thread. It paints only when asked (a changed scene, the mouse): idle means no renders.
//
// VTK draws into a native child window (a QOpenGLWindow in a window container), not into a
// QOpenGLWidget: with a QOpenGLWidget anywhere in it, Qt composites the whole top-level window
// through OpenGL on every repaint of any widget (a label, a progress bar), which on a software
// rasterizer (Mesa's llvmpipe, as on CI and remote machines) cost ~40 ms per repaint of a
// 1600 x 1100 window. Here widgets repaint as plain raster widgets and only a changed scene
// costs an OpenGL frame.
#pragma once

#include <QImage>
#include <QPoint>
#include <QRect>
#include <QStringList>
#include <QWidget>

#include <vtkSmartPointer.h>

class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkRenderer;
class vtkInteractorStyleTrackballCamera;
class vtkCallbackCommand;
class vtkObject;
class QEnterEvent;
class QWindow;
class QRubberBand;
class QKeyEvent;
class QMouseEvent;
class QWheelEvent;

namespace gf::ui {

class VtkWindow;

class VtkView : public QWidget {
    Q_OBJECT
public:
    explicit VtkView(QWidget* parent = nullptr);
    ~VtkView() override;

    vtkRenderer* renderer() const;
    vtkGenericOpenGLRenderWindow* renderWindow() const;
    /// Ask for a frame (coalesced with other requests until the next paint).
    void requestRender();
    /// Fit the camera to the visible props.
    void resetView();
    /// Number of frames drawn on screen (tests and timing); grabs do not count.
    int frames() const { return frames_; }
    /// The current picture: renders the scene into an offscreen buffer and reads it back
    /// (null before the view was first shown).
    QImage grabFramebuffer();
    /// The native window VTK draws into (it receives the screen's mouse, keys and drops).
    QWindow* nativeWindow() const;

signals:
    /// A left click without drag, in widget pixels (top-left origin, device-independent).
    void clicked(QPoint pos);
    /// Ctrl + left drag: the rectangle dragged, in widget pixels (the rubber-band selection).
    void rectSelected(QRect rect);
    /// Emitted at the end of every frame drawn on screen (after VTK drew).
    void rendered();
    /// The user pressed R (reset view); the owner frames what matters.
    void resetRequested();
    /// Files or folders dropped on the view (the window beneath does not see those drops).
    void filesDropped(QStringList paths);

protected:
    // Events delivered to the widget itself (QTest sends them here); those of the screen go to
    // the native window, which hands them to the same handlers.
    void mousePressEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;

private:
    friend class VtkWindow;
    static void onVtkEvent(vtkObject* caller, unsigned long eventId, void* clientData,
                           void* callData);
    void setEventPosition(const QPointF& p, Qt::KeyboardModifiers mods);
    double dpr() const;
    // Called by the window (GL context current).
    void initializeVtk();
    void resizeVtk(int w, int h);
    /// Render the scene and blit it into `framebuffer` (GL name).
    void renderInto(unsigned framebuffer);
    void paintFrame(unsigned framebuffer);
    // Input, from either the widget or the window.
    void handlePress(QMouseEvent* e);
    void handleRelease(QMouseEvent* e);
    void handleMove(QMouseEvent* e);
    void handleWheel(QWheelEvent* e);
    bool handleKey(QKeyEvent* e);
    void handleEnter();
    void handleLeave();

    VtkWindow* window_ = nullptr;
    QWidget* container_ = nullptr;
    vtkSmartPointer<vtkGenericOpenGLRenderWindow> vtkWindow_;
    vtkSmartPointer<vtkRenderer> renderer_;
    vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
    vtkSmartPointer<vtkInteractorStyleTrackballCamera> style_;
    vtkSmartPointer<vtkCallbackCommand> callback_;
    QPoint pressPos_;
    bool pressed_ = false;
    bool banding_ = false;        ///< a Ctrl + left drag is drawing a rubber band
    QRubberBand* band_ = nullptr; ///< top-level: the native VTK window would cover a child
    bool painting_ = false;       ///< inside Render()
    bool initialized_ = false;
    int frames_ = 0;
};

} // namespace gf::ui
