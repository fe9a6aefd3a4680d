#pragma once

// The 3D scene panel: an OpenSceneGraph viewer that renders on a thread of its own into an
// offscreen surfaceless EGL context, and shows each finished image in a plain widget. The
// window stays out of OpenGL composition (a QOpenGLWidget would make Qt compose the whole
// window through OpenGL, tens of milliseconds a repaint without a GPU), so the GUI thread only
// ever copies an image. Drag to orbit, right-drag or wheel to zoom, middle-drag to pan, Space
// for the home view.
//
// The scene graph belongs to the render thread once the view shows it: change it only through
// post(), which runs the change there before the next frame.

#include <QImage>
#include <QWidget>

#include <functional>
#include <memory>
#include <osg/Node>
#include <osg/ref_ptr>

namespace evlm::widgets {

class SceneView3D : public QWidget {
    Q_OBJECT

public:
    explicit SceneView3D(QWidget* parent = nullptr);
    ~SceneView3D() override;

    /// Shows `scene` from now on; the camera stays where the operator put it.
    void setScene(osg::ref_ptr<osg::Node> scene);
    /// Runs `change` on the render thread before the next frame (any thread), and draws a new
    /// frame after it: the one way to change the scene graph the view shows.
    void post(std::function<void()> change);
    /// Frames that reached the widget.
    int framesDrawn() const { return m_frames; }
    /// The last frame shown.
    QImage grabFramebuffer() const { return m_image; }
    /// Empty while rendering works; else why it does not (no EGL driver).
    QString renderError() const { return m_error; }
    void home();

protected:
    void paintEvent(QPaintEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

private:
    void showFrame(const QImage& image);
    void showError(const QString& error);

    struct Renderer;
    std::unique_ptr<Renderer> m_renderer;
    QImage m_image;
    QString m_error;
    int m_frames = 0;
};

} // namespace evlm::widgets
