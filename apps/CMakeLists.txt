file(GLOB CLBENCH_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(clbench_cli ${CLBENCH_APP_SOURCES})
set_target_properties(clbench_cli PROPERTIES OUTPUT_NAME clbench
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
# opencv_core: `bench cpu` runs the ORB front end, whose header holds OpenCV types
target_link_libraries(clbench_cli PRIVATE clbench::clbench clbench_warnings CLI11::CLI11
                      nlohmann_json::nlohmann_json opencv_core)
install(TARGETS clbench_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
