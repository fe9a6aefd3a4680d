# One QtTest executable per class under test, registered with ctest. Every test runs headless:
# QT_QPA_PLATFORM=offscreen, or xcb under Xvfb for the few that need a real window system.

# evlm_add_test(<name> SOURCES ... LIBRARIES ... [PLATFORM offscreen|xcb] [ENVIRONMENT ...]
#               [THREADED] [EACH_FUNCTION] [LONG_FUNCTIONS f ...])
# EACH_FUNCTION registers the executable as <name>.f for each test function its first source
# declares under "private slots:" rather than once as <name>: ctest then runs them side by side
# (for functions that wait on something real, such as an arm moving in real time). Read from the
# source, so a function added there is never left out.
# THREADED marks a test whose code under test runs on more than one thread (the loop worker, the
# approval gate, the session writer, a test's HTTP server): the ThreadSanitizer job runs these
# (`ctest -L threaded`) and builds only them (target evlm_threaded_tests).
# LONG_FUNCTIONS (with EACH_FUNCTION) labels those functions "long": the ones that repeat whole
# trials many times over for their figures (the paper's tasks over the driver, a thousand
# primitives at each failure rate). The plain suite runs them; the sanitizer jobs leave them
# out (`ctest -LE long`), since every path they take is run under the sanitizers by a shorter
# test, and together they were a third of the AddressSanitizer job's time.
# A sanitizer build runs several times slower: its per-test timeout is raised with
# -DEVLM_TEST_TIMEOUT (seconds).
set(EVLM_TEST_TIMEOUT 300 CACHE STRING "Seconds a test may run before ctest stops it")
add_custom_target(evlm_threaded_tests)

# The test functions a QtTest source declares under "private slots:", into `out`: its _data
# functions and init/cleanup left out (QtTest runs those with each function).
function(evlm_test_functions source out)
    file(READ ${source} text)
    string(REGEX MATCH "private slots:[^}]*}" declared "${text}")
    string(REGEX MATCHALL "void [A-Za-z0-9_]+\\(\\)" functions "${declared}")
    set(names)
    foreach(f IN LISTS functions)
        string(REGEX REPLACE "void ([A-Za-z0-9_]+)\\(\\)" "\\1" f "${f}")
        if(NOT f MATCHES "_data$" AND NOT f MATCHES "^(init|cleanup)(TestCase)?$")
            list(APPEND names ${f})
        endif()
    endforeach()
    if(NOT names)
        message(FATAL_ERROR "${source}: no test functions under \"private slots:\"")
    endif()
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${source})
    set(${out} ${names} PARENT_SCOPE)
endfunction()

function(evlm_add_test name)
    cmake_parse_arguments(ARG "THREADED;EACH_FUNCTION" "PLATFORM"
                          "SOURCES;LIBRARIES;ENVIRONMENT;LONG_FUNCTIONS" ${ARGN})
    if(ARG_LONG_FUNCTIONS AND NOT ARG_EACH_FUNCTION)
        message(FATAL_ERROR "${name}: LONG_FUNCTIONS needs EACH_FUNCTION")
    endif()
    if(NOT ARG_PLATFORM)
        set(ARG_PLATFORM offscreen)
    endif()
    qt_add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE Qt6::Test evlm_warnings ${ARG_LIBRARIES})
    target_compile_definitions(${name} PRIVATE
        EVLM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EVLM_BINARY_DIR="${PROJECT_BINARY_DIR}")
    set(tests)
    if(ARG_EACH_FUNCTION)
        list(GET ARG_SOURCES 0 source)
        evlm_test_functions(${CMAKE_CURRENT_SOURCE_DIR}/${source} functions)
        foreach(f IN LISTS functions)
            add_test(NAME ${name}.${f} COMMAND ${name} ${f})
            list(APPEND tests ${name}.${f})
        endforeach()
        foreach(f IN LISTS ARG_LONG_FUNCTIONS)
            if(NOT f IN_LIST functions)
                message(FATAL_ERROR "${name}: LONG_FUNCTIONS names ${f}, which ${source} does not declare")
            endif()
        endforeach()
    else()
        add_test(NAME ${name} COMMAND ${name})
        set(tests ${name})
    endif()
    set_tests_properties(${tests} PROPERTIES
        ENVIRONMENT "QT_QPA_PLATFORM=${ARG_PLATFORM};${ARG_ENVIRONMENT}"
        TIMEOUT ${EVLM_TEST_TIMEOUT})
    foreach(t IN LISTS tests)
        set(labels)
        if(ARG_THREADED)
            list(APPEND labels threaded)
        endif()
        string(REPLACE "${name}." "" f "${t}")
        if(f IN_LIST ARG_LONG_FUNCTIONS)
            list(APPEND labels long)
        endif()
        if(labels)
            set_tests_properties(${t} PROPERTIES LABELS "${labels}")
        endif()
    endforeach()
    if(ARG_THREADED)
        add_dependencies(evlm_threaded_tests ${name})
    endif()
endfunction()

add_subdirectory(engine)
add_subdirectory(robot)
add_subdirectory(widgets)
add_subdirectory(app)
add_subdirectory(fuzz)
