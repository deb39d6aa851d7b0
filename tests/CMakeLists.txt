# One test binary per module folder: tests/<module>/**/*_test.cpp -> <module>_test (label
# unit), tests/<module>/*_integration_test.cpp -> <module>_integration_test (label
# integration). Labels `slow` and `benchmark` are not run by scripts/test.sh; `slurm` is (below).
find_package(GTest REQUIRED)
include(GoogleTest)
# Google Benchmark (libbenchmark-dev): tests/<module>/*_benchmark.cpp -> <module>_benchmark,
# an executable run by hand (not a ctest).
find_package(benchmark QUIET)

set(CLBENCH_TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data)

function(clbench_add_test_binary name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE clbench::clbench clbench_warnings GTest::gtest_main ${OpenCV_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE
    CLBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CLBENCH_BINARY_DIR="${PROJECT_BINARY_DIR}"
    CLBENCH_TEST_DATA_DIR="${CLBENCH_TEST_DATA_DIR}"
    CLBENCH_CLI="$<TARGET_FILE:clbench_cli>")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB CLBENCH_TEST_MODULES LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${CLBENCH_TEST_MODULES})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(module ${dir} NAME)
  file(GLOB_RECURSE all_tests CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  file(GLOB_RECURSE integration_tests CONFIGURE_DEPENDS ${dir}/*_integration_test.cpp)
  file(GLOB_RECURSE slow_tests CONFIGURE_DEPENDS ${dir}/*_slow_test.cpp)
  set(unit_tests ${all_tests})
  if(integration_tests OR slow_tests)
    list(REMOVE_ITEM unit_tests ${integration_tests} ${slow_tests})
  endif()
  if(unit_tests)
    clbench_add_test_binary(${module}_test unit ${unit_tests})
  endif()
  if(integration_tests)
    clbench_add_test_binary(${module}_integration_test integration ${integration_tests})
    add_dependencies(${module}_integration_test clbench_cli)
  endif()
  if(slow_tests)
    clbench_add_test_binary(${module}_slow_test slow ${slow_tests})
  endif()
  file(GLOB_RECURSE benchmarks CONFIGURE_DEPENDS ${dir}/*_benchmark.cpp)
  if(benchmarks AND benchmark_FOUND)
    add_executable(${module}_benchmark ${benchmarks})
    target_link_libraries(${module}_benchmark PRIVATE clbench::clbench clbench_warnings benchmark::benchmark_main)
  endif()
endforeach()

# The layers, held at build time: every estimation header compiles on its own with only the
# core, config, sensors and estimation headers on the include path (no render, world,
# dynamics, sim or control header), so an estimator sees sensor data and nothing else.
set(layer_dir ${CMAKE_CURRENT_BINARY_DIR}/layer_check)
file(MAKE_DIRECTORY ${layer_dir}/include/clbench)
foreach(layer core config sensors estimation)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/clbench/${layer}
       ${layer_dir}/include/clbench/${layer} SYMBOLIC)
endforeach()
file(GLOB_RECURSE estimation_headers CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/include/clbench/estimation/*.hpp)
set(layer_sources)
foreach(header ${estimation_headers})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/include ${header})
  string(MAKE_C_IDENTIFIER ${rel} name)
  set(source ${layer_dir}/${name}.cpp)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${rel}\"\n")
  list(APPEND layer_sources ${source})
endforeach()
add_library(clbench_layer_check OBJECT ${layer_sources})
target_include_directories(clbench_layer_check PRIVATE ${layer_dir}/include)
target_include_directories(clbench_layer_check SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(clbench_layer_check PRIVATE Eigen3::Eigen clbench_warnings)

# The install test: install into a scratch prefix, build the example experiment program
# docs/examples/custom_estimator against it with find_package(clbench), and run it.
add_test(NAME install.example_program
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/docs/examples/custom_estimator
          -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test
          -P ${PROJECT_SOURCE_DIR}/tests/install/run_example_test.cmake)
set_tests_properties(install.example_program PROPERTIES LABELS integration TIMEOUT 600)

# The Slurm test: a real one-node cluster (installed and started by the test, stopped
# afterwards) runs the smoke sweep as a job array. Label `slurm`; scripts/test.sh runs it.
add_test(NAME sweep.slurm_cluster
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/slurm_cluster_test.sh
          $<TARGET_FILE:clbench_cli> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/slurm-test)
set_tests_properties(sweep.slurm_cluster PROPERTIES LABELS slurm TIMEOUT 900)

# The layout of the C++ files: every one as .clang-format says (scripts/check-format.sh).
add_test(NAME style.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
set_tests_properties(style.clang_format PROPERTIES LABELS unit TIMEOUT 300)
