evlm_add_test(tst_mainwindow SOURCES tst_mainwindow.cpp LIBRARIES evlm_widgets)
add_dependencies(tst_mainwindow explorevlm) # for the compiled translation it loads
evlm_add_test(tst_views SOURCES tst_views.cpp LIBRARIES evlm_widgets)
