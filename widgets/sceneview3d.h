#pragma once

// The 3D scene panel: an OpenSceneGraph viewer inside a QOpenGLWidget, showing whatever scene
// the composition root hands it (the simulated world and the arm, rebuilt as the arm moves).
// Drag to orbit, right-drag or wheel to zoom, middle-drag to pan, Space for the home view.

#include <QOpenGLWidget>

#include <osg/Node>
#include <osg/ref_ptr>

namespace osgViewer {
class Viewer;
class GraphicsWindowEmbedded;
} // namespace osgViewer

namespace osg {
class Group;
}

namespace evlm::widgets {

class SceneView3D : public QOpenGLWidget {
    Q_OBJECT

public:
    explicit SceneView3D(QWidget* parent = nullptr);
    ~SceneView3D() override;

    /// Shows `scene` from now on (GUI thread); the camera stays where the operator put it.
    void setScene(osg::ref_ptr<osg::Node> scene);
    int framesDrawn() const { return m_frames; }
    void home();

protected:
    void initializeGL() override;
    void resizeGL(int width, int height) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

private:
    osg::ref_ptr<osgViewer::Viewer> m_viewer;
    osg::ref_ptr<osgViewer::GraphicsWindowEmbedded> m_window;
    osg::ref_ptr<osg::Group> m_root;
    int m_frames = 0;
};

} // namespace evlm::widgets
