evlm_add_test(tst_ur5kinematics SOURCES tst_ur5kinematics.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_scenes SOURCES tst_scenes.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_bddl SOURCES tst_bddl.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_armmodel SOURCES tst_armmodel.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_simulatedarm SOURCES tst_simulatedarm.cpp LIBRARIES evlm_robot THREADED
    EACH_FUNCTION LONG_FUNCTIONS failureInjectionRates everySceneSolvable)
set_tests_properties(tst_simulatedarm.failureInjectionRates PROPERTIES COST 90)
evlm_add_test(tst_mishaps SOURCES tst_mishaps.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_collision SOURCES tst_collision.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_route SOURCES tst_route.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_recovery SOURCES tst_recovery.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_digitaltwin SOURCES tst_digitaltwin.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_simulatedcamera SOURCES tst_simulatedcamera.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_closedloop SOURCES tst_closedloop.cpp LIBRARIES evlm_robot THREADED)
evlm_add_test(tst_loopworker SOURCES tst_loopworker.cpp LIBRARIES evlm_robot THREADED)
evlm_add_test(tst_vlmloop SOURCES tst_vlmloop.cpp LIBRARIES evlm_robot THREADED)
evlm_add_test(tst_rig SOURCES tst_rig.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_urprotocols SOURCES tst_urprotocols.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_uremulator SOURCES tst_uremulator.cpp LIBRARIES evlm_robot THREADED)
evlm_add_test(tst_polyscope SOURCES tst_polyscope.cpp LIBRARIES evlm_robot THREADED)
evlm_add_test(tst_externalcontrol SOURCES tst_externalcontrol.cpp LIBRARIES evlm_robot THREADED)
# Beside busy tests (ThreadSanitizer's job at -j3) the servoj check failed once: it reads the
# controller's clock from the test's own thread, which is no program thread and so wakes
# periods late outside the clock's lockstep. Alone it passes every time; it runs alone.
set_tests_properties(tst_externalcontrol PROPERTIES RUN_SERIAL TRUE)
# The emulated UR moves in real time: each function runs beside the others (the CPU is mostly
# idle while the arm moves); the whole-loop ones run on a clock twenty times faster.
evlm_add_test(tst_urrobot SOURCES tst_urrobot.cpp LIBRARIES evlm_robot THREADED EACH_FUNCTION)
evlm_add_test(tst_detectors SOURCES tst_detectors.cpp LIBRARIES evlm_robot THREADED)
evlm_add_test(tst_cameras SOURCES tst_cameras.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_perceptionnoise SOURCES tst_perceptionnoise.cpp LIBRARIES evlm_robot)
# The paper's five tasks over the driver and the emulator on a clock twenty times faster.
evlm_add_test(tst_urtasks SOURCES tst_urtasks.cpp LIBRARIES evlm_robot THREADED EACH_FUNCTION
    LONG_FUNCTIONS thePapersTasksReachTheGoalOverTheDriver)
set_tests_properties(tst_urtasks.thePapersTasksReachTheGoalOverTheDriver PROPERTIES COST 110)
