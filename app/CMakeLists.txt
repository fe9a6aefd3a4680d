# The console: the composition root that knows concrete robots and widgets together.
# evlm_console is the console without its main(), so the tests drive the same wiring.
qt_add_library(evlm_console STATIC console/consolesession.cpp console/consolesession.h
    console/calibrationcontroller.cpp console/calibrationcontroller.h
    console/controllerpresenter.cpp console/controllerpresenter.h
    console/dialogs.cpp console/dialogs.h
    console/jobrunner.cpp console/jobrunner.h
    console/rigview.cpp console/rigview.h
    console/runassembler.cpp console/runassembler.h
    console/stallprobe.cpp console/stallprobe.h)
target_include_directories(evlm_console PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evlm_console PUBLIC evlm_widgets evlm_robot evlm_engine PRIVATE evlm_warnings)
qt_add_executable(explorevlm console/main.cpp)
# The window's icon, the same file the desktop entry names.
qt_add_resources(explorevlm "explorevlm_icon" PREFIX "/icons" BASE ${PROJECT_SOURCE_DIR}/resources/icons
    FILES ${PROJECT_SOURCE_DIR}/resources/icons/explorevlm.svg)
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
    cli/benchperception.cpp cli/benchtables.cpp cli/importbddl.cpp cli/trialrecord.cpp cli/trialrecord.h cli/trials.cpp cli/trials.h cli/vlmflags.cpp cli/vlmflags.h
    cli/workers.cpp cli/workers.h)
target_compile_definitions(explorevlm-cli PRIVATE EVLM_VERSION="${PROJECT_VERSION}")
# Qt Gui for the charts of bench tables, drawn offscreen with QPainter.
target_link_libraries(explorevlm-cli PRIVATE evlm_robot evlm_engine evlm_warnings evlm_opencv
    Qt6::Gui)

# The man pages, written from the programs' own --help (app/manpage.cmake) so the two never differ.
set(evlm_man_pages)
foreach(program explorevlm-cli explorevlm)
    if(program STREQUAL "explorevlm")
        set(summary "watch and steer closed-loop robot task planning with vision-language models")
    else()
        set(summary "the headless runner of ExploreVLM Console")
    endif()
    # Installed compressed, as Debian's policy asks (gzip -n: no time stamp, the same bytes).
    add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${program}.1 ${CMAKE_CURRENT_BINARY_DIR}/${program}.1.gz
        COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}> -DNAME=${program}
                -DVERSION=${PROJECT_VERSION} "-DSUMMARY=${summary}"
                -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${program}.1 -P ${CMAKE_CURRENT_SOURCE_DIR}/manpage.cmake
        COMMAND gzip -9nkf ${CMAKE_CURRENT_BINARY_DIR}/${program}.1
        DEPENDS ${program} ${CMAKE_CURRENT_SOURCE_DIR}/manpage.cmake
        COMMENT "Writing the man page of ${program} from its --help" VERBATIM)
    list(APPEND evlm_man_pages ${CMAKE_CURRENT_BINARY_DIR}/${program}.1.gz)
endforeach()
# Not in the sanitizer builds, which nobody installs (their programs would run at build time).
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    add_custom_target(evlm_man_pages DEPENDS ${evlm_man_pages})
else()
    add_custom_target(evlm_man_pages ALL DEPENDS ${evlm_man_pages})
endif()

# The installed layout (cmake --install, and the .deb of scripts/package.sh): programs in bin/,
# the data they find relative to themselves in share/explorevlm/ (engine/knowledgebase.h).
include(GNUInstallDirs)
install(TARGETS explorevlm explorevlm-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(evlm_data ${CMAKE_INSTALL_DATADIR}/explorevlm)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/ DESTINATION ${evlm_data}/resources
    PATTERN screenshots EXCLUDE PATTERN icons EXCLUDE PATTERN "*.desktop" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/prompts/ DESTINATION ${evlm_data}/prompts)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/explorevlm_zh_CN.qm DESTINATION ${evlm_data}/translations)
install(FILES ${PROJECT_SOURCE_DIR}/resources/explorevlm.desktop
    DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES ${PROJECT_SOURCE_DIR}/resources/icons/explorevlm.svg
    DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
install(FILES ${evlm_man_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/explorevlm-console)
