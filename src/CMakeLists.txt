# libclbench: one library, one folder per module under src/ (sources found by glob so a
# module adds files without editing this list).
file(GLOB_RECURSE CLBENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

add_library(clbench SHARED ${CLBENCH_SOURCES} ${CLBENCH_VERSION_CPP})
add_library(clbench::clbench ALIAS clbench)
add_dependencies(clbench clbench_version_stamp)
set_target_properties(clbench PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME clbench)

target_include_directories(clbench
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(clbench PRIVATE
  CLBENCH_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  CLBENCH_SOURCE_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(clbench
  PUBLIC Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE clbench_warnings yaml-cpp ${CLBENCH_OPENCV_LIBS} embree Ceres::ceres PkgConfig::ODE
          SQLite::SQLite3 tinyobjloader::tinyobjloader ZLIB::ZLIB PkgConfig::STB)

install(TARGETS clbench EXPORT clbenchTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
