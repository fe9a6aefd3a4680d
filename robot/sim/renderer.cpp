#include "robot/sim/renderer.h"

#include "engine/knowledgebase.h"
#include "robot/armmodel.h"
#include "robot/sim/scenenode.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <opencv2/core.hpp>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <exception>
#include <mutex>
#include <osg/BlendFunc>
#include <osg/Geode>
#include <osg/Group>
#include <osg/Light>
#include <osg/LightModel>
#include <osg/LightSource>
#include <osg/Material>
#include <osg/MatrixTransform>
#include <osg/ShapeDrawable>
#include <osgViewer/Viewer>
#include <thread>

namespace evlm::sim {

Eigen::Isometry3d CameraSetup::cameraToBase() const {
    const Eigen::Vector3d forward = (target - eye).normalized();
    Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
    if (right.norm() < 1e-9) {
        right = Eigen::Vector3d::UnitY() * -1.0; // looking straight down
    }
    right.normalize();
    const Eigen::Vector3d down = forward.cross(right);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear().col(0) = right;
    t.linear().col(1) = down;
    t.linear().col(2) = forward;
    t.translation() = eye;
    return t;
}

namespace {

// The light: its direction in OpenGL's eye frame (x right, y up, z toward the viewer), its
// diffuse and ambient colours (the material takes the object's colour for both).
constexpr float kLightInEye[3] = {-0.45f, 0.35f, 1.0f};
constexpr float kLightDiffuse[3] = {0.72f, 0.72f, 0.70f};
constexpr float kLightAmbient[3] = {0.22f, 0.22f, 0.24f};

} // namespace

Lighting rendererLighting() {
    Lighting l;
    // The optical frame looks along +z with +y down: the eye frame with y and z turned over.
    l.towardLight = Eigen::Vector3d(kLightInEye[0], -kLightInEye[1], -kLightInEye[2]).normalized();
    l.ambient = Eigen::Vector3d(kLightAmbient[0], kLightAmbient[1], kLightAmbient[2]);
    l.diffuse = Eigen::Vector3d(kLightDiffuse[0], kLightDiffuse[1], kLightDiffuse[2]);
    return l;
}

namespace {

constexpr double kNear = 0.05;
constexpr double kFar = 6.0;

const char* eglErrorName(EGLint e) {
    switch (e) {
    case EGL_SUCCESS:
        return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
        return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ALLOC:
        return "EGL_BAD_ALLOC";
    case EGL_BAD_CONFIG:
        return "EGL_BAD_CONFIG";
    case EGL_BAD_MATCH:
        return "EGL_BAD_MATCH";
    case EGL_BAD_ATTRIBUTE:
        return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_DISPLAY:
        return "EGL_BAD_DISPLAY";
    case EGL_BAD_ACCESS:
        return "EGL_BAD_ACCESS";
    case EGL_BAD_CONTEXT:
        return "EGL_BAD_CONTEXT";
    case EGL_BAD_SURFACE:
        return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
        return "EGL_CONTEXT_LOST";
    default:
        return "another EGL error";
    }
}

[[noreturn]] void eglFail(const std::string& what) {
    throw RenderError("cannot render offscreen: " + what + " failed (" +
                      eglErrorName(eglGetError()) +
                      "); install Mesa's EGL driver (scripts/setup.sh installs libegl-mesa0 and "
                      "libgl1-mesa-dri)");
}

/// One drawn box, cylinder or sphere of an object: an object may be several (a cabinet's
/// walls and door), all with the object's instance id.
struct Part {
    Shape shape;
    Eigen::Vector3d centre;
    Eigen::Vector3d size;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

void addPanel(std::vector<Part>& parts, const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
    parts.push_back({Shape::Box, (min + max) / 2, max - min});
}

/// A box with some of its six faces as walls of thickness w: a hollow container.
void addShell(std::vector<Part>& parts, const Eigen::AlignedBox3d& b, double w, bool top,
              bool front) {
    const Eigen::Vector3d lo = b.min(), hi = b.max();
    addPanel(parts, lo, {hi.x(), hi.y(), lo.z() + w}); // bottom
    addPanel(parts, {hi.x() - w, lo.y(), lo.z()}, hi); // back
    addPanel(parts, lo, {hi.x(), lo.y() + w, hi.z()}); // right (-y)
    addPanel(parts, {lo.x(), hi.y() - w, lo.z()}, hi); // left (+y)
    if (top) {
        addPanel(parts, {lo.x(), lo.y(), hi.z() - w}, hi);
    }
    if (front) {
        addPanel(parts, lo, {lo.x() + w, hi.y(), hi.z()});
    }
}

std::vector<Part> partsOf(const World& world, const Object& o) {
    std::vector<Part> parts;
    const Eigen::AlignedBox3d b = world.box(o.id);
    const KnowledgeBase& kb = world.knowledge();
    // A handle stands out of every drawer's and door's front, as in a kitchen.
    auto addHandle = [&] {
        if (const auto h = world.handle(o.id)) {
            parts.push_back({Shape::Box, h->centre, h->size, h->rotation});
        }
    };
    if (o.mechanism == Mechanism::Drawer) {
        addShell(parts, b, o.wall, false, true); // an open-top tray with its front panel
        addHandle();
        return parts;
    }
    if (o.mechanism == Mechanism::DoorHingeLeft || o.mechanism == Mechanism::DoorHingeRight) {
        addShell(parts, b, o.wall, true, false);
        // The door: a panel across the front, turned about the hinge by the open fraction.
        const bool left = o.mechanism == Mechanism::DoorHingeLeft;
        const double width = b.sizes().y();
        const double angle = (left ? -1.0 : 1.0) * o.openFraction * M_PI / 2;
        const Eigen::Vector3d hinge(b.min().x(), left ? b.max().y() : b.min().y(), b.center().z());
        const Eigen::Matrix3d r =
            Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        const Eigen::Vector3d half(-o.wall / 2, (left ? -1.0 : 1.0) * width / 2, 0);
        parts.push_back({Shape::Box, hinge + r * half, {o.wall, width, b.sizes().z()}, r});
        addHandle();
        return parts;
    }
    if (kb.isA(o.category, "container") && kb.isA(o.category, "open_top")) {
        addShell(parts, b, o.wall, false, true);
        return parts;
    }
    // A lying or turned object: its own shape along its own axes (a bottle on its side).
    if (o.lying() || o.yaw != 0.0) {
        parts.push_back({o.shape, b.center(), o.size, o.rotation()});
    } else {
        parts.push_back({o.shape, b.center(), b.sizes()});
    }
    // A draped cover is drawn as a box around what it covers: it hides it completely.
    if (o.placement.kind == Placement::Kind::On && kb.isA(o.category, "cover") &&
        !world.is(o.placement.parent, "surface")) {
        parts.back().shape = Shape::Box;
    }
    return parts;
}

osg::ref_ptr<osg::Node> makeNode(const Part& p, const osg::Vec4& color, bool lit) {
    osg::ref_ptr<osg::Shape> shape;
    switch (p.shape) {
    case Shape::Box:
        shape = new osg::Box(osg::Vec3(), 1.0f);
        break;
    case Shape::Cylinder:
        shape = new osg::Cylinder(osg::Vec3(), 0.5f, 1.0f);
        break;
    case Shape::Sphere:
        shape = new osg::Sphere(osg::Vec3(), 0.5f);
        break;
    }
    osg::ref_ptr<osg::TessellationHints> hints = new osg::TessellationHints;
    hints->setDetailRatio(0.5f); // llvmpipe is fast enough for a few thousand triangles
    osg::ref_ptr<osg::ShapeDrawable> drawable = new osg::ShapeDrawable(shape.get(), hints.get());
    drawable->setColor(color);
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->addDrawable(drawable.get());
    if (lit) {
        osg::ref_ptr<osg::Material> material = new osg::Material;
        material->setColorMode(osg::Material::AMBIENT_AND_DIFFUSE);
        material->setSpecular(osg::Material::FRONT_AND_BACK, osg::Vec4(0.15f, 0.15f, 0.15f, 1));
        material->setShininess(osg::Material::FRONT_AND_BACK, 24.0f);
        geode->getOrCreateStateSet()->setAttributeAndModes(material.get());
    }
    osg::Matrixd m;
    m.makeIdentity();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            // osg matrices are row vectors: M(c, r) holds the rotation's (r, c).
            m(c, r) = p.rotation(r, c) * p.size[c];
        }
    }
    m(3, 0) = p.centre.x();
    m(3, 1) = p.centre.y();
    m(3, 2) = p.centre.z();
    osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform(m);
    t->addChild(geode.get());
    return t;
}

} // namespace

namespace {

osg::Matrixd matrixOf(const Eigen::Vector3d& centre, const Eigen::Vector3d& size,
                      const Eigen::Matrix3d& rotation) {
    osg::Matrixd m;
    m.makeIdentity();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            m(c, r) = rotation(r, c) * size[c]; // osg matrices are row vectors
        }
    }
    m(3, 0) = centre.x();
    m(3, 1) = centre.y();
    m(3, 2) = centre.z();
    return m;
}

} // namespace

std::vector<ScenePart> sceneParts(const World& world, const robot::ArmModel& arm,
                                  const ArmState& state) {
    std::vector<ScenePart> out;
    for (const auto& o : world.objects()) {
        for (const Part& p : partsOf(world, o)) {
            out.push_back({p.shape, p.centre, p.size, p.rotation,
                           Eigen::Vector4f(o.rgb.x(), o.rgb.y(), o.rgb.z(), 1.0f)});
        }
    }
    const std::vector<ScenePart> robot = armParts(arm, state);
    out.insert(out.end(), robot.begin(), robot.end());
    return out;
}

std::vector<ExtraBox> armShapes(const robot::ArmModel& arm, const ArmState& state) {
    std::vector<ExtraBox> out;
    for (const ScenePart& p : armParts(arm, state)) {
        out.push_back({p.centre, p.size, p.rotation, p.rgba.head<3>(), p.shape, true});
    }
    return out;
}

std::vector<ScenePart> armParts(const robot::ArmModel& arm, const ArmState& state) {
    std::vector<ScenePart> out;
    // The arm: a cylinder along each link, a sphere at each joint, the gripper's fingers.
    const auto poses = arm.linkPoses(state.joints);
    const Eigen::Vector4f metal(0.62f, 0.66f, 0.72f, 1.0f);
    const Eigen::Vector4f joint(0.20f, 0.40f, 0.70f, 1.0f);
    const Eigen::Vector4f dark(0.15f, 0.15f, 0.17f, 1.0f);
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < 7; ++i) {
        const Eigen::Vector3d at = poses[i].translation();
        const Eigen::Vector3d along = at - previous;
        // Always as many parts, so that the view moves them rather than rebuilding.
        const double length = std::max(along.norm(), 1e-3);
        const Eigen::Matrix3d r =
            along.norm() > 1e-3
                ? Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), along.normalized())
                      .toRotationMatrix()
                : Eigen::Matrix3d::Identity();
        out.push_back({Shape::Cylinder, (at + previous) / 2, {0.07, 0.07, length}, r, metal});
        out.push_back({Shape::Sphere, at, {0.09, 0.09, 0.09}, Eigen::Matrix3d::Identity(), joint});
        previous = at;
    }
    const Eigen::Isometry3d tcp = poses[7];
    const Eigen::Isometry3d flange = poses[6];
    const Eigen::Matrix3d r = tcp.linear();
    const double opening = 0.085 * (1.0 - std::clamp(state.gripper, 0.0, 1.0));
    out.push_back({Shape::Box,
                   (flange.translation() + tcp.translation()) / 2 - r * Eigen::Vector3d(0, 0, 0.03),
                   {0.09, 0.05, 0.05},
                   r,
                   dark});
    for (double side : {-1.0, 1.0}) {
        out.push_back(
            {Shape::Box,
             tcp.translation() + r * Eigen::Vector3d(side * (opening / 2 + 0.008), 0, -0.01),
             {0.016, 0.022, 0.05},
             r,
             dark});
    }
    return out;
}

SceneNodeCache::SceneNodeCache()
    : m_root(new osg::Group) {
    // The shapes are unit shapes scaled by their transforms: normals need renormalising.
    m_root->getOrCreateStateSet()->setMode(GL_NORMALIZE, osg::StateAttribute::ON);
}

void SceneNodeCache::update(const std::vector<ScenePart>& parts) {
    bool same = parts.size() == m_parts.size();
    for (std::size_t i = 0; same && i < parts.size(); ++i) {
        same = parts[i].shape == m_parts[i].shape && parts[i].rgba == m_parts[i].rgba;
    }
    if (!same) {
        ++m_rebuilds;
        m_root->removeChildren(0, m_root->getNumChildren());
        m_transforms.clear();
        for (const auto& p : parts) {
            const osg::Vec4 color(p.rgba.x(), p.rgba.y(), p.rgba.z(), p.rgba.w());
            osg::ref_ptr<osg::Node> node =
                makeNode({p.shape, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()}, color, true);
            auto* t = static_cast<osg::MatrixTransform*>(node.get());
            m_transforms.emplace_back(t);
            m_root->addChild(t);
        }
    }
    for (std::size_t i = 0; i < parts.size(); ++i) {
        m_transforms[i]->setMatrix(matrixOf(parts[i].centre, parts[i].size, parts[i].rotation));
    }
    m_parts = parts;
}

struct SceneRenderer::Private {
    int width = 0;
    int height = 0;
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLSurface surface = EGL_NO_SURFACE;
    EGLContext context = EGL_NO_CONTEXT;
    osg::ref_ptr<osgViewer::Viewer> viewer;
    std::string description;
    std::mutex mutex; // one render at a time: OSG and the context are not shared
};

SceneRenderer::SceneRenderer(int width, int height)
    : d(std::make_unique<Private>()) {
    d->width = width;
    d->height = height;
    // The context (and with it llvmpipe's rasterizer threads, which inherit the nice value of
    // the thread that creates them) is made on a helper thread at a lower priority: software
    // rendering takes every core for a moment at each frame, and the robot's I/O (the RTDE
    // stream, a UR emulator's control cycle, the GUI) must not wait behind it. Raising one's
    // nice value needs no privilege.
    std::exception_ptr failed;
    std::thread maker([this, &failed] {
        errno = 0;
        const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
        if (errno == 0) {
            setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)),
                        std::min(nice + kRenderNiceness, 19));
        }
        try {
            makeContext();
        } catch (...) {
            failed = std::current_exception();
        }
    });
    maker.join();
    if (failed) {
        std::rethrow_exception(failed);
    }
}

void SceneRenderer::makeContext() {
    const int width = d->width;
    const int height = d->height;
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!getPlatformDisplay) {
        eglFail("eglGetPlatformDisplayEXT lookup");
    }
    d->display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (d->display == EGL_NO_DISPLAY || !eglInitialize(d->display, &major, &minor)) {
        eglFail("initialising the surfaceless EGL display");
    }
    const EGLint configAttributes[] = {EGL_SURFACE_TYPE,
                                       EGL_PBUFFER_BIT,
                                       EGL_RED_SIZE,
                                       8,
                                       EGL_GREEN_SIZE,
                                       8,
                                       EGL_BLUE_SIZE,
                                       8,
                                       EGL_DEPTH_SIZE,
                                       24,
                                       EGL_RENDERABLE_TYPE,
                                       EGL_OPENGL_BIT,
                                       EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (!eglChooseConfig(d->display, configAttributes, &config, 1, &count) || count == 0) {
        eglFail("choosing an RGB, 24-bit depth pbuffer configuration");
    }
    const EGLint surfaceAttributes[] = {EGL_WIDTH, width, EGL_HEIGHT, height, EGL_NONE};
    d->surface = eglCreatePbufferSurface(d->display, config, surfaceAttributes);
    if (d->surface == EGL_NO_SURFACE) {
        eglFail("creating a pbuffer");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        eglFail("binding desktop OpenGL");
    }
    // Debian's OpenSceneGraph draws with the fixed-function pipeline: a compatibility profile.
    const EGLint contextAttributes[] = {EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                        EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL_NONE};
    d->context = eglCreateContext(d->display, config, EGL_NO_CONTEXT, contextAttributes);
    if (d->context == EGL_NO_CONTEXT) {
        eglFail("creating a compatibility-profile OpenGL context");
    }
    if (!eglMakeCurrent(d->display, d->surface, d->surface, d->context)) {
        eglFail("making the context current");
    }
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    d->description =
        std::string(renderer ? renderer : "?") + ", OpenGL " + (version ? version : "?");

    d->viewer = new osgViewer::Viewer;
    d->viewer->setThreadingModel(osgViewer::Viewer::SingleThreaded);
    d->viewer->setUpViewerAsEmbeddedInWindow(0, 0, width, height);
    d->viewer->setLightingMode(osg::View::NO_LIGHT);
    d->viewer->getCamera()->setComputeNearFarMode(osg::CullSettings::DO_NOT_COMPUTE_NEAR_FAR);
    d->viewer->getCamera()->setClearColor(osg::Vec4(0, 0, 0, 1)); // the id pass's background
    d->viewer->getCamera()->setViewport(0, 0, width, height);
    eglMakeCurrent(d->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

SceneRenderer::~SceneRenderer() {
    if (d->display != EGL_NO_DISPLAY) {
        eglMakeCurrent(d->display, d->surface, d->surface, d->context);
        d->viewer = nullptr; // releases GL objects while the context is current
        eglMakeCurrent(d->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (d->context != EGL_NO_CONTEXT) {
            eglDestroyContext(d->display, d->context);
        }
        if (d->surface != EGL_NO_SURFACE) {
            eglDestroySurface(d->display, d->surface);
        }
        eglTerminate(d->display);
    }
}

std::string SceneRenderer::glDescription() const {
    return d->description;
}

namespace {

/// The projection that reproduces the pinhole intrinsics, pixel centres included, and the view
/// from the camera's pose.
void aim(osg::Camera* cam, const CameraSetup& camera, int w, int h) {
    const CameraIntrinsics& k = camera.intrinsics;
    cam->setProjectionMatrixAsFrustum(-(k.cx + 0.5) * kNear / k.fx, (w - k.cx - 0.5) * kNear / k.fx,
                                      -(h - k.cy - 0.5) * kNear / k.fy, (k.cy + 0.5) * kNear / k.fy,
                                      kNear, kFar);
    const Eigen::Isometry3d pose = camera.cameraToBase();
    const Eigen::Vector3d eye = pose.translation();
    const Eigen::Vector3d forward = pose.linear().col(2);
    const Eigen::Vector3d up = -pose.linear().col(1);
    cam->setViewMatrixAsLookAt(
        osg::Vec3d(eye.x(), eye.y(), eye.z()),
        osg::Vec3d(eye.x() + forward.x(), eye.y() + forward.y(), eye.z() + forward.z()),
        osg::Vec3d(up.x(), up.y(), up.z()));
}

/// One light for the colour pass.
void lightColourPass(osg::Group* lit) {
    osg::StateSet* s = lit->getOrCreateStateSet();
    osg::ref_ptr<osg::Light> light = new osg::Light(0);
    // Directional, from above and behind the camera's left: tops bright, fronts darker,
    // sides darker still, so edges between objects of similar colour stay visible.
    // In absolute coordinates a light is placed in the eye frame: it moves with the camera.
    light->setPosition(osg::Vec4(kLightInEye[0], kLightInEye[1], kLightInEye[2], 0.0f));
    light->setDiffuse(osg::Vec4(kLightDiffuse[0], kLightDiffuse[1], kLightDiffuse[2], 1));
    light->setAmbient(osg::Vec4(kLightAmbient[0], kLightAmbient[1], kLightAmbient[2], 1));
    light->setSpecular(osg::Vec4(0.2f, 0.2f, 0.2f, 1));
    osg::ref_ptr<osg::LightSource> source = new osg::LightSource;
    source->setLight(light.get());
    source->setReferenceFrame(osg::LightSource::ABSOLUTE_RF);
    lit->addChild(source.get());
    s->setMode(GL_LIGHTING, osg::StateAttribute::ON);
    s->setMode(GL_LIGHT0, osg::StateAttribute::ON);
    s->setMode(GL_NORMALIZE, osg::StateAttribute::ON); // the shapes are scaled
    osg::ref_ptr<osg::LightModel> model = new osg::LightModel;
    model->setTwoSided(true);
    model->setAmbientIntensity(osg::Vec4(0, 0, 0, 1));
    s->setAttributeAndModes(model.get());
}

/// Exact ids: nothing may blend, dither, fog or light the flat colours.
void flattenIdPass(osg::Group* flat) {
    // Exact ids: nothing may blend, dither, fog or light the flat colours.
    osg::StateSet* s = flat->getOrCreateStateSet();
    const auto off =
        osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE | osg::StateAttribute::PROTECTED;
    for (GLenum mode : {GLenum(GL_LIGHTING), GLenum(GL_BLEND), GLenum(GL_DITHER), GLenum(GL_FOG),
                        GLenum(GL_MULTISAMPLE)}) {
        s->setMode(mode, off);
    }
    s->setTextureMode(0, GL_TEXTURE_2D, off);
}

/// Depth in metres from the depth buffer, and instance ids from the flat pass's colours.
void decode(const cv::Mat& window, const cv::Mat& idRgb, RenderedImages& out) {
    const int w = window.cols, h = window.rows;
    out.depth = cv::Mat::zeros(h, w, CV_32FC1);
    out.ids = cv::Mat::zeros(h, w, CV_16UC1);
    for (int y = 0; y < h; ++y) {
        const float* zw = window.ptr<float>(y);
        float* depth = out.depth.ptr<float>(y);
        const cv::Vec3b* idp = idRgb.ptr<cv::Vec3b>(y);
        std::uint16_t* ids = out.ids.ptr<std::uint16_t>(y);
        for (int x = 0; x < w; ++x) {
            if (zw[x] < 1.0f) {
                const double ndc = 2.0 * zw[x] - 1.0;
                depth[x] =
                    static_cast<float>(2.0 * kNear * kFar / (kFar + kNear - ndc * (kFar - kNear)));
            }
            ids[x] = static_cast<std::uint16_t>(idp[x][0] | (idp[x][1] << 8));
        }
    }
}

} // namespace

RenderedImages SceneRenderer::render(const World& world, const CameraSetup& camera,
                                     const std::vector<ExtraBox>& extras) {
    std::lock_guard lock(d->mutex);
    eglBindAPI(EGL_OPENGL_API); // per thread: this one may never have rendered before
    if (!eglMakeCurrent(d->display, d->surface, d->surface, d->context)) {
        eglFail("making the context current");
    }
    const int w = d->width, h = d->height;

    osg::Camera* cam = d->viewer->getCamera();
    aim(cam, camera, w, h);

    // Build both passes from the same parts.
    osg::ref_ptr<osg::Group> lit = new osg::Group;
    osg::ref_ptr<osg::Group> flat = new osg::Group;
    const auto& objects = world.objects();
    for (std::size_t i = 0; i < objects.size(); ++i) {
        const Object& o = objects[i];
        const unsigned id = static_cast<unsigned>(i + 1);
        const osg::Vec4 color(o.rgb.x(), o.rgb.y(), o.rgb.z(), 1.0f);
        const osg::Vec4 idColor((id & 0xff) / 255.0f, ((id >> 8) & 0xff) / 255.0f, 0.0f, 1.0f);
        for (const Part& p : partsOf(world, o)) {
            lit->addChild(makeNode(p, color, true));
            flat->addChild(makeNode(p, idColor, false));
        }
    }
    const osg::Vec4 armId((kArmInstance & 0xff) / 255.0f, ((kArmInstance >> 8) & 0xff) / 255.0f,
                          0.0f, 1.0f);
    for (const ExtraBox& e : extras) {
        const Part p{e.shape, e.centre, e.size, e.rotation};
        lit->addChild(makeNode(p, osg::Vec4(e.rgb.x(), e.rgb.y(), e.rgb.z(), 1.0f), true));
        flat->addChild(makeNode(p, e.arm ? armId : osg::Vec4(0, 0, 0, 1), false));
    }
    lightColourPass(lit.get());
    flattenIdPass(flat.get());

    RenderedImages out;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    auto frame = [&](osg::Node* root) {
        d->viewer->setSceneData(root);
        d->viewer->frame();
        glFinish();
    };

    cam->setClearColor(osg::Vec4(0.78f, 0.80f, 0.82f, 1)); // a pale lab wall behind the table
    frame(lit.get());
    cam->setClearColor(osg::Vec4(0, 0, 0, 1)); // id 0: background
    cv::Mat rgb(h, w, CV_8UC3);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rgb.data);
    cv::Mat window(h, w, CV_32FC1);
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, window.data);

    frame(flat.get());
    cv::Mat idRgb(h, w, CV_8UC3);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, idRgb.data);
    d->viewer->setSceneData(nullptr);
    eglMakeCurrent(d->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);

    // OpenGL rows run bottom-up; images run top-down.
    cv::flip(rgb, out.rgb, 0);
    cv::flip(window, window, 0);
    cv::flip(idRgb, idRgb, 0);
    decode(window, idRgb, out);
    return out;
}

} // namespace evlm::sim
