# The console: the composition root that knows concrete robots and widgets together.
# evlm_console is the console without its main(), so the tests drive the same wiring.
qt_add_library(evlm_console STATIC console/consolesession.cpp console/consolesession.h
    console/stallprobe.cpp console/stallprobe.h)
target_include_directories(evlm_console PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evlm_console PUBLIC evlm_widgets evlm_robot evlm_engine PRIVATE evlm_warnings)
qt_add_executable(explorevlm console/main.cpp)
target_compile_definitions(explorevlm PRIVATE EVLM_VERSION="${PROJECT_VERSION}")
target_link_libraries(explorevlm PRIVATE evlm_console evlm_warnings)
# The console benchmark: the GUI thread's longest stall while a task runs (a figure, not a test).
qt_add_executable(explorevlm-bench-console console/benchconsole.cpp)
target_link_libraries(explorevlm-bench-console PRIVATE evlm_console evlm_warnings)
# lupdate reads the console's and the widgets' sources (Qt 6.4 has no SOURCE_TARGETS yet).
file(GLOB_RECURSE evlm_translated_sources CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/app/console/*.cpp ${PROJECT_SOURCE_DIR}/widgets/*.cpp
    ${PROJECT_SOURCE_DIR}/widgets/*.h)
qt_add_translations(explorevlm
    TS_FILES ${PROJECT_SOURCE_DIR}/translations/explorevlm_zh_CN.ts
    SOURCES ${evlm_translated_sources}
    INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR})

# The headless runner: the same engine, for tests, benchmarks and the paper's tables.
qt_add_executable(explorevlm-cli cli/main.cpp cli/commands.cpp cli/commands.h cli/simcommands.cpp
    cli/benchcommand.cpp cli/benchvlm.cpp cli/runcommand.cpp cli/urcommands.cpp cli/perceptioncommands.cpp
    cli/benchperception.cpp cli/benchtables.cpp cli/importbddl.cpp cli/trialrecord.cpp cli/trialrecord.h cli/trials.cpp cli/trials.h cli/vlmflags.cpp cli/vlmflags.h)
target_compile_definitions(explorevlm-cli PRIVATE EVLM_VERSION="${PROJECT_VERSION}")
# Qt Gui for the charts of bench tables, drawn offscreen with QPainter.
target_link_libraries(explorevlm-cli PRIVATE evlm_robot evlm_engine evlm_warnings evlm_opencv
    Qt6::Gui)
