# The robot side: the simulated world, arm and camera, UR5 kinematics, the UR5 + Robotiq
# drivers. Implements the Robot and Camera interfaces that engine/ defines.
add_library(evlm_robot STATIC
    armmodel.cpp armmodel.h
    rig.cpp rig.h
    ur5kinematics.cpp ur5kinematics.h
    camera/calibration.cpp camera/calibration.h
    camera/calibrationrun.cpp camera/calibrationrun.h
    camera/robotmask.cpp camera/robotmask.h
    camera/foldercamera.cpp camera/foldercamera.h
    camera/v4l2.cpp camera/v4l2.h
    camera/v4l2camera.cpp camera/v4l2camera.h
    detect/detections.cpp detect/detections.h
    detect/detectorclients.cpp detect/detectorclients.h
    detect/detectserver.cpp detect/detectserver.h
    detect/scenedetector.cpp detect/scenedetector.h
    sim/bddl.cpp sim/bddl.h
    sim/calibrationboard.cpp sim/calibrationboard.h
    sim/graphaccuracy.cpp sim/graphaccuracy.h
    sim/failureprofile.cpp sim/failureprofile.h
    sim/landing.cpp sim/landing.h
    sim/perceptionnoise.cpp sim/perceptionnoise.h
    sim/renderer.cpp sim/renderer.h
    sim/scenefile.cpp sim/scenefile.h
    sim/scenenode.h
    sim/simulatedarm.cpp sim/simulatedarm.h
    sim/collision.cpp sim/collision.h
    sim/route.cpp sim/route.h
    sim/digitaltwin.cpp sim/digitaltwin.h
    sim/simulatedcamera.cpp sim/simulatedcamera.h
    sim/world.cpp sim/world.h
    ur/bytes.h
    ur/controllerstate.cpp ur/controllerstate.h
    ur/dashboard.cpp ur/dashboard.h
    ur/primary.cpp ur/primary.h
    ur/robotstate.cpp ur/robotstate.h
    ur/robotiq.cpp ur/robotiq.h
    ur/rtde.cpp ur/rtde.h
    ur/rtdeclient.cpp ur/rtdeclient.h
    ur/scriptgen.cpp ur/scriptgen.h
    ur/urrobot.cpp ur/urrobot.h ur/urrobotoptions.h
    ur/urdriver.cpp ur/urdriver.h
    ur/urcontroller.cpp ur/urcontroller.h
    ur/worldlink.cpp ur/worldlink.h
    ur/tcp.cpp ur/tcp.h
    ur/emulator/controller.cpp ur/emulator/controller.h
    ur/emulator/lockstep.cpp ur/emulator/lockstep.h
    ur/emulator/emulator.cpp ur/emulator/emulator.h
    ur/emulator/programstore.cpp ur/emulator/programstore.h
    ur/emulator/scriptsockets.cpp ur/emulator/scriptsockets.h
    ur/emulator/statereport.cpp ur/emulator/statereport.h
    ur/emulator/urscript.cpp ur/emulator/urscript.h
    ur/emulator/worldmover.cpp ur/emulator/worldmover.h
)
target_include_directories(evlm_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evlm_robot
    PUBLIC evlm_engine Eigen3::Eigen evlm_osg
    PRIVATE evlm_warnings OpenGL::EGL urdfdom::urdfdom_model evlm_opencv)
