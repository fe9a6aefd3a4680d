# Runs the real executables: flags, exit codes, and the console opening under Xvfb. Each
# function is a process of its own, so ctest runs them side by side.
evlm_add_test(tst_commandline SOURCES tst_commandline.cpp
    LIBRARIES Qt6::Gui nlohmann_json::nlohmann_json evlm_robot EACH_FUNCTION
    LONG_FUNCTIONS importedBddlProblemsRunToTheirGoals benchTablesShardsMergeAndResume)
target_compile_definitions(tst_commandline PRIVATE
    EVLM_CONSOLE_PATH="$<TARGET_FILE:explorevlm>" EVLM_CLI_PATH="$<TARGET_FILE:explorevlm-cli>")
add_dependencies(tst_commandline explorevlm explorevlm-cli)
target_include_directories(tst_commandline PRIVATE ${PROJECT_SOURCE_DIR})

# The emulated UR driven from the command line, on a clock ten times faster than the wall clock:
# each function runs beside the others and beside tst_commandline rather than after them.
evlm_add_test(tst_rehearsal SOURCES tst_rehearsal.cpp commandrun.h EACH_FUNCTION
    LONG_FUNCTIONS theRehearsalInDetectServersHelpReachesTheGoal
                   theEmulatedUrsMishapsAreRecoveredFrom)
target_compile_definitions(tst_rehearsal PRIVATE EVLM_CLI_PATH="$<TARGET_FILE:explorevlm-cli>")
add_dependencies(tst_rehearsal explorevlm-cli)
target_include_directories(tst_rehearsal PRIVATE ${PROJECT_SOURCE_DIR})
# The longest tests first (ctest's own costs are empty on a fresh clone), so that -j2 ends with
# the short ones rather than waiting on one long one.
set_tests_properties(tst_rehearsal.theRehearsalInDetectServersHelpReachesTheGoal
                     tst_rehearsal.theEmulatedUrsMishapsAreRecoveredFrom PROPERTIES COST 40)
set_tests_properties(tst_commandline.importedBddlProblemsRunToTheirGoals
                     tst_commandline.benchTablesShardsMergeAndResume PROPERTIES COST 40)

# The console's window and session together, driven as an operator would (Xvfb: a real window
# system, as the console's GL view needs). Not THREADED: under ThreadSanitizer every hand-over
# inside Debian's uninstrumented Qt (QString sharing, the D-Bus and thread-pool threads, posted
# events) is reported, hundreds per run; the loop worker's signals to the GUI thread are checked
# by tst_loopworker under ThreadSanitizer, and this test runs under AddressSanitizer.
evlm_add_test(tst_console SOURCES tst_console.cpp LIBRARIES evlm_console PLATFORM xcb
    ENVIRONMENT QT_XCB_GL_INTEGRATION=xcb_egl)
# Alone: its runs move the arm in real time (at 20x), and a loaded machine only makes it slow.
set_tests_properties(tst_console PROPERTIES RUN_SERIAL TRUE)

# The console's rooms on their own: the controller presenter on a scripted controller, and the
# job runner (Qt Core alone, built with its one source file, so that ThreadSanitizer checks it
# without building the widgets).
evlm_add_test(tst_consolerooms SOURCES tst_consolerooms.cpp LIBRARIES evlm_console)
evlm_add_test(tst_jobrunner SOURCES tst_jobrunner.cpp ${PROJECT_SOURCE_DIR}/app/console/jobrunner.cpp
    ${PROJECT_SOURCE_DIR}/app/console/jobrunner.h LIBRARIES Qt6::Core THREADED)
target_include_directories(tst_jobrunner PRIVATE ${PROJECT_SOURCE_DIR})

# The Debian package, built by CPack, unpacked with dpkg -x and run from there. Not in the
# sanitizer builds: a package of instrumented programs is nothing anyone installs.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    add_test(NAME package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR})
    set_tests_properties(package PROPERTIES TIMEOUT ${EVLM_TEST_TIMEOUT} RUN_SERIAL TRUE)
endif()
