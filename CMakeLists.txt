cmake_minimum_required(VERSION 3.25)
project(ExploreVLMConsole VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Closed-loop robot task planning with vision-language models")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(EVLM_WERROR "Treat compiler warnings as errors (the scripts and CI turn this on)" OFF)
option(EVLM_BUILD_TESTS "Build the QtTest executables and register them with ctest" ON)
# Two cores build this project, and some sixty executables link the engine: gold (binutils, so
# always there) links them in about half the time of the default linker. With clang's
# AddressSanitizer gold warns "Cannot export local symbol '__asan_...'" for the runtime's own
# hidden symbols: harmless (reports, leaks and libFuzzer work as with the default linker).
option(EVLM_GOLD "Link with gold when the toolchain has it" ON)
if(EVLM_GOLD)
    include(CheckLinkerFlag)
    check_linker_flag(CXX "-fuse-ld=gold" EVLM_HAVE_GOLD)
    if(EVLM_HAVE_GOLD)
        add_link_options(-fuse-ld=gold)
    endif()
endif()

if(NOT CMAKE_CXX_COMPILER_LAUNCHER)
    find_program(EVLM_CCACHE ccache)
    if(EVLM_CCACHE)
        set(CMAKE_CXX_COMPILER_LAUNCHER "${EVLM_CCACHE}")
    endif()
endif()

# Every project target takes its warning flags from here; third-party headers come in as
# SYSTEM includes through their imported targets, so their warnings do not count.
# Structs are initialised by name (C++20 designated initialisers: SceneNode{.id = "cup",
# .category = "cup"}), the fields left out taking their defaults; GCC 12's
# -Wmissing-field-initializers counts those as missing, so it is off.
add_library(evlm_warnings INTERFACE)
target_compile_options(evlm_warnings INTERFACE -Wall -Wextra -Wpedantic
                       -Wno-missing-field-initializers $<$<BOOL:${EVLM_WERROR}>:-Werror>)

find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Test LinguistTools)
qt_standard_project_setup()
find_package(nlohmann_json 3.2 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CURL REQUIRED)
find_package(urdfdom REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

# OpenSceneGraph comes through CMake's find module, which defines no imported targets.
find_package(OpenSceneGraph 3.6 REQUIRED COMPONENTS osgViewer osgGA osgDB osgUtil)
add_library(evlm_osg INTERFACE)
target_include_directories(evlm_osg SYSTEM INTERFACE ${OPENSCENEGRAPH_INCLUDE_DIRS})
target_link_libraries(evlm_osg INTERFACE ${OPENSCENEGRAPH_LIBRARIES} OpenGL::GL)

# OpenCV: Debian's split module packages ship no OpenCVConfig.cmake (only the 240-package
# libopencv-dev does), so fall back to finding the headers and module libraries directly.
# videoio and calib3d are unused today and kept on purpose: the camera and calibration work
# (the D435 and webcam readers, chessboard intrinsics, hand-eye calibration) builds on them.
set(EVLM_OPENCV_MODULES core imgproc imgcodecs videoio calib3d)
find_package(OpenCV 4 QUIET COMPONENTS ${EVLM_OPENCV_MODULES})
add_library(evlm_opencv INTERFACE)
if(OpenCV_FOUND)
    target_include_directories(evlm_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(evlm_opencv INTERFACE ${OpenCV_LIBS})
else()
    find_path(EVLM_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
    target_include_directories(evlm_opencv SYSTEM INTERFACE ${EVLM_OPENCV_INCLUDE_DIR})
    foreach(module IN LISTS EVLM_OPENCV_MODULES)
        find_library(EVLM_OPENCV_${module} NAMES opencv_${module} REQUIRED)
        target_link_libraries(evlm_opencv INTERFACE ${EVLM_OPENCV_${module}})
    endforeach()
endif()

add_subdirectory(engine)
add_subdirectory(robot)
add_subdirectory(widgets)
add_subdirectory(app)

# The Debian package (scripts/package.sh): what `cmake --install` lays out, with the Debian
# packages it needs. dpkg-shlibdeps finds the libraries the programs link; the rest are what
# they load at run time (Qt's platform and SVG plugins, Mesa's software OpenGL, the CJK font).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME explorevlm-console)
set(CPACK_PACKAGE_VENDOR "ExploreVLM Console developers")
set(CPACK_PACKAGE_CONTACT "ExploreVLM Console developers <explorevlm@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION "ExploreVLM Console runs closed-loop robot task planning with \
vision-language models (the ExploreVLM method) on a UR5 with a Robotiq 2F-85 and a RealSense \
D435, or on a simulated arm: the console for lab operators and explorevlm-cli for headless runs.")
set(CPACK_PACKAGE_INSTALL_DIRECTORY /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "qt6-qpa-plugins, libqt6svg6, libgl1-mesa-dri, libegl-mesa0, fonts-wqy-microhei | fonts-noto-cjk")
include(CPack)

if(EVLM_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
