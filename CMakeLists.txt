cmake_minimum_required(VERSION 3.22)
project(clbench VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Closed-loop benchmarking of stereo visual-inertial SLAM")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CLBENCH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CLBENCH_BUILD_APPS "Build the clbench command-line tool" ON)
option(CLBENCH_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# --- dependencies (all from Debian 12's packages; see scripts/install-deps.sh) ---
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d video calib3d)
# the library links only these: imgcodecs would load GDAL and ~130 more shared libraries
# at every start of the program (about 0.17 s of CPU); images are read with stb_image
# and PNGs written by our own encoder on zlib (src/core/image_codec.cpp). Tests may use
# all of OpenCV_LIBS.
set(CLBENCH_OPENCV_LIBS opencv_core opencv_imgproc opencv_features2d opencv_video opencv_calib3d)
find_package(embree 3 REQUIRED)
find_package(Ceres REQUIRED COMPONENTS SuiteSparse)  # sparse Schur solvers of the estimators
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

# Shared compile settings for every target of this project.
add_library(clbench_warnings INTERFACE)
# -Wno-missing-field-initializers: parameter fields are declared with C++20 designated
# initializers ({.unit = "m", .doc = "..."}) that leave the other members at their defaults.
target_compile_options(clbench_warnings INTERFACE -Wall -Wextra -Wpedantic
                       -Wno-missing-field-initializers
                       $<$<BOOL:${CLBENCH_WARNINGS_AS_ERRORS}>:-Werror>)

# --- version stamp (regenerated at every build so the git revision stays true) ---
set(CLBENCH_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(clbench_version_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUTPUT=${CLBENCH_VERSION_CPP} -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/version_stamp.cmake
  BYPRODUCTS ${CLBENCH_VERSION_CPP}
  COMMENT "" VERBATIM)

add_subdirectory(src)
if(CLBENCH_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(CLBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- install and package config ---
install(DIRECTORY include/clbench DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY configs assets DESTINATION ${CMAKE_INSTALL_DATADIR}/clbench)
install(EXPORT clbenchTargets NAMESPACE clbench::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clbench)
configure_package_config_file(cmake/clbenchConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/clbenchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clbench
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/clbenchConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/clbenchConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/clbenchConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clbench)
