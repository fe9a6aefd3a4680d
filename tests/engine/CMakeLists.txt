# Engine tests link Qt Core and Qt Test only (QTEST_GUILESS_MAIN): the engine needs no GUI.
evlm_add_test(tst_scenegraph SOURCES tst_scenegraph.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_action SOURCES tst_action.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_plan SOURCES tst_plan.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_feedback SOURCES tst_feedback.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_planverifier SOURCES tst_planverifier.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_jsontext SOURCES tst_jsontext.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_formalgoal SOURCES tst_formalgoal.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_knowledgebase SOURCES tst_knowledgebase.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_symbolicplanner SOURCES tst_symbolicplanner.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_belief SOURCES tst_belief.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_graphvalidator SOURCES tst_graphvalidator.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_geometricperception SOURCES tst_geometricperception.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_chatclient SOURCES tst_chatclient.cpp LIBRARIES evlm_engine THREADED)
evlm_add_test(tst_vlmmodules SOURCES tst_vlmmodules.cpp LIBRARIES evlm_engine)
evlm_add_test(tst_operatorgate SOURCES tst_operatorgate.cpp LIBRARIES evlm_engine THREADED)
evlm_add_test(tst_session SOURCES tst_session.cpp LIBRARIES evlm_engine THREADED)
evlm_add_test(tst_obstacles SOURCES tst_obstacles.cpp LIBRARIES evlm_engine)
# The loop's rules on fakes alone: no simulator, no renderer.
evlm_add_test(tst_taskloop SOURCES tst_taskloop.cpp LIBRARIES evlm_engine)

# Proves the layer rule on the built binaries: no Qt Gui, Widgets, OpenGL or OpenSceneGraph.
set(evlm_engine_tests tst_scenegraph tst_action tst_plan tst_feedback tst_planverifier tst_jsontext
    tst_formalgoal tst_knowledgebase tst_symbolicplanner tst_belief tst_graphvalidator tst_geometricperception
    tst_chatclient tst_vlmmodules tst_operatorgate tst_session tst_obstacles tst_taskloop)
set(evlm_engine_test_files)
foreach(t IN LISTS evlm_engine_tests)
    list(APPEND evlm_engine_test_files $<TARGET_FILE:${t}>)
endforeach()
add_test(NAME engine_links_no_gui
    COMMAND ${CMAKE_COMMAND} "-DBINARIES=${evlm_engine_test_files}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_gui.cmake)
