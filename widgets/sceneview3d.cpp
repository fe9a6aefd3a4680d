#include "widgets/sceneview3d.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QSurfaceFormat>
#include <QWheelEvent>

#include <osg/Group>
#include <osgGA/TrackballManipulator>
#include <osgViewer/GraphicsWindow>
#include <osgViewer/Viewer>

namespace evlm::widgets {

namespace {

int osgButton(Qt::MouseButton b) {
    switch (b) {
    case Qt::LeftButton:
        return 1;
    case Qt::MiddleButton:
        return 2;
    case Qt::RightButton:
        return 3;
    default:
        return 0;
    }
}

} // namespace

SceneView3D::SceneView3D(QWidget* parent)
    : QOpenGLWidget(parent)
    , m_viewer(new osgViewer::Viewer)
    , m_root(new osg::Group) {
    setObjectName(QStringLiteral("sceneView3D"));
    QSurfaceFormat format = QSurfaceFormat::defaultFormat();
    format.setDepthBufferSize(24);
    format.setRenderableType(QSurfaceFormat::OpenGL); // OSG draws with desktop OpenGL
    setFormat(format);
    setMinimumSize(200, 150);
    setFocusPolicy(Qt::StrongFocus);
    setToolTip(tr("Drag to orbit, right-drag or wheel to zoom, middle-drag to pan, Space: home"));
    m_window = m_viewer->setUpViewerAsEmbeddedInWindow(0, 0, width(), height());
    m_viewer->setThreadingModel(osgViewer::Viewer::SingleThreaded);
    m_viewer->setKeyEventSetsDone(0);
    m_viewer->setQuitEventSetsDone(false);
    m_viewer->setSceneData(m_root.get());
    m_viewer->getCamera()->setClearColor(osg::Vec4(0.78f, 0.80f, 0.82f, 1.0f));
    auto* manipulator = new osgGA::TrackballManipulator;
    manipulator->setAllowThrow(false);
    // From the front left, above the robot's shoulder, looking at the table.
    manipulator->setHomePosition(osg::Vec3d(-0.9, 1.1, 1.2), osg::Vec3d(0.55, 0.0, 0.1),
                                 osg::Vec3d(0, 0, 1));
    m_viewer->setCameraManipulator(manipulator);
}

SceneView3D::~SceneView3D() {
    makeCurrent();
    m_viewer = nullptr;
    doneCurrent();
}

void SceneView3D::setScene(osg::ref_ptr<osg::Node> scene) {
    m_root->removeChildren(0, m_root->getNumChildren());
    if (scene) {
        m_root->addChild(scene.get());
    }
    update();
}

void SceneView3D::home() {
    m_viewer->getCameraManipulator()->home(0.0);
    update();
}

void SceneView3D::initializeGL() {
    home();
}

void SceneView3D::resizeGL(int w, int h) {
    const qreal ratio = devicePixelRatioF();
    const int pw = static_cast<int>(w * ratio);
    const int ph = static_cast<int>(h * ratio);
    m_window->getEventQueue()->windowResize(0, 0, pw, ph);
    m_window->resized(0, 0, pw, ph);
    m_viewer->getCamera()->setViewport(0, 0, pw, ph);
    m_viewer->getCamera()->setProjectionMatrixAsPerspective(
        45.0, static_cast<double>(pw) / std::max(1, ph), 0.05, 20.0);
}

void SceneView3D::paintGL() {
    // Qt draws this widget into its own framebuffer object: OSG must render into that one.
    m_window->setDefaultFboId(defaultFramebufferObject());
    m_viewer->frame();
    ++m_frames;
}

void SceneView3D::mousePressEvent(QMouseEvent* e) {
    m_window->getEventQueue()->mouseButtonPress(static_cast<float>(e->position().x()),
                                                static_cast<float>(e->position().y()),
                                                osgButton(e->button()));
    update();
}

void SceneView3D::mouseReleaseEvent(QMouseEvent* e) {
    m_window->getEventQueue()->mouseButtonRelease(static_cast<float>(e->position().x()),
                                                  static_cast<float>(e->position().y()),
                                                  osgButton(e->button()));
    update();
}

void SceneView3D::mouseMoveEvent(QMouseEvent* e) {
    m_window->getEventQueue()->mouseMotion(static_cast<float>(e->position().x()),
                                           static_cast<float>(e->position().y()));
    update();
}

void SceneView3D::wheelEvent(QWheelEvent* e) {
    m_window->getEventQueue()->mouseScroll(e->angleDelta().y() > 0
                                               ? osgGA::GUIEventAdapter::SCROLL_UP
                                               : osgGA::GUIEventAdapter::SCROLL_DOWN);
    update();
}

void SceneView3D::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_Space) {
        home();
        return;
    }
    QOpenGLWidget::keyPressEvent(e);
}

} // namespace evlm::widgets
