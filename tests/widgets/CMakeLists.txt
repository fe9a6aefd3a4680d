evlm_add_test(tst_mainwindow SOURCES tst_mainwindow.cpp LIBRARIES evlm_widgets)
add_dependencies(tst_mainwindow explorevlm) # for the compiled translation it loads
target_compile_definitions(tst_mainwindow PRIVATE EVLM_LUPDATE="$<TARGET_FILE:Qt6::lupdate>")
evlm_add_test(tst_views SOURCES tst_views.cpp LIBRARIES evlm_widgets)
evlm_add_test(tst_consolemodel SOURCES tst_consolemodel.cpp LIBRARIES evlm_widgets)
