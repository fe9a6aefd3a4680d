evlm_add_test(tst_ur5kinematics SOURCES tst_ur5kinematics.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_scenes SOURCES tst_scenes.cpp LIBRARIES evlm_robot)
