# The operator's views: views of engine models, no loop logic.
qt_add_library(evlm_widgets STATIC
    approvalpanel.cpp approvalpanel.h
    verdictquestion.cpp verdictquestion.h
    calibrationwizard.cpp calibrationwizard.h
    cameraview.cpp cameraview.h
    consolemodel.cpp consolemodel.h
    consolesettings.cpp consolesettings.h
    feedbackview.cpp feedbackview.h
    graphview.cpp graphview.h
    mainwindow.cpp mainwindow.h
    planview.cpp planview.h
    prompteditor.cpp prompteditor.h
    controllerpanel.cpp controllerpanel.h
    robotstatusview.cpp robotstatusview.h
    sceneview3d.cpp sceneview3d.h
    sessionplayer.cpp sessionplayer.h
    resultcells.cpp resultcells.h
    resultswindow.cpp resultswindow.h
    settingsdialog.cpp settingsdialog.h
    windowlayouts.cpp windowlayouts.h
)
target_include_directories(evlm_widgets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evlm_widgets
    PUBLIC evlm_engine Qt6::Widgets evlm_osg
    PRIVATE evlm_warnings OpenGL::EGL)
