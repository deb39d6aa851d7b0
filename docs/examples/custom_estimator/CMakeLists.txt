# An experiment program built against an installed clbench:
#   cmake -S docs/examples/custom_estimator -B build-example -DCMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.22)
project(custom_estimator_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(clbench REQUIRED)
add_executable(custom_estimator main.cpp)
target_link_libraries(custom_estimator PRIVATE clbench::clbench)
set_target_properties(custom_estimator PROPERTIES BUILD_RPATH "${clbench_DIR}/../..")
