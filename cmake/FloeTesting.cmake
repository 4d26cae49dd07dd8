include(GoogleTest)

# floe_add_unit_test(<name> SOURCES a.cpp ... LIBS lib ... [LABELS extra])
# One GoogleTest executable; each TEST becomes a ctest test labelled 'unit'.
function(floe_add_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main floe_warnings)
  target_compile_definitions(${name} PRIVATE
    FLOE_SOURCE_DIR="${FLOE_SOURCE_DIR}"
    FLOE_SHARED_DIR="${FLOE_SHARED_DIR}"
    FLOE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "unit;${ARG_LABELS}")
endfunction()

# floe_add_benchmark(<name> SOURCES ... LIBS ...): a Google Benchmark program.
# Not run by ctest (the machine is shared and noisy); scripts/bench runs them.
function(floe_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT FLOE_BUILD_BENCHMARKS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark floe_warnings)
  target_compile_definitions(${name} PRIVATE
    FLOE_SOURCE_DIR="${FLOE_SOURCE_DIR}" FLOE_SHARED_DIR="${FLOE_SHARED_DIR}")
endfunction()

# floe_add_netns_test(<name> COMMAND ...): a test that uses udpm:// LCM. It
# runs inside a private network namespace (scripts/netns-run), so
# parallel tests never cross-talk and nothing leaves the machine.
function(floe_add_netns_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "COMMAND;LABELS" ${ARGN})
  add_test(NAME ${name}
    COMMAND ${FLOE_SOURCE_DIR}/scripts/netns-run ${ARG_COMMAND})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "integration;${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "FLOE_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FLOE_SOURCE_DIR=${FLOE_SOURCE_DIR};FLOE_SHARED_DIR=${FLOE_SHARED_DIR}")
endfunction()
