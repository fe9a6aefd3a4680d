evlm_add_test(tst_ur5kinematics SOURCES tst_ur5kinematics.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_scenes SOURCES tst_scenes.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_armmodel SOURCES tst_armmodel.cpp LIBRARIES evlm_robot)
evlm_add_test(tst_simulatedarm SOURCES tst_simulatedarm.cpp LIBRARIES evlm_robot)
