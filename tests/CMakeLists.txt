# One QtTest executable per class under test, registered with ctest. Every test runs headless:
# QT_QPA_PLATFORM=offscreen, or xcb under Xvfb for the few that need a real window system.

# evlm_add_test(<name> SOURCES ... LIBRARIES ... [PLATFORM offscreen|xcb] [ENVIRONMENT ...])
function(evlm_add_test name)
    cmake_parse_arguments(ARG "" "PLATFORM" "SOURCES;LIBRARIES;ENVIRONMENT" ${ARGN})
    if(NOT ARG_PLATFORM)
        set(ARG_PLATFORM offscreen)
    endif()
    qt_add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE Qt6::Test evlm_warnings ${ARG_LIBRARIES})
    target_compile_definitions(${name} PRIVATE
        EVLM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EVLM_BINARY_DIR="${PROJECT_BINARY_DIR}")
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES
        ENVIRONMENT "QT_QPA_PLATFORM=${ARG_PLATFORM};${ARG_ENVIRONMENT}"
        TIMEOUT 300)
endfunction()

add_subdirectory(engine)
add_subdirectory(robot)
add_subdirectory(widgets)
add_subdirectory(app)
add_subdirectory(fuzz)
