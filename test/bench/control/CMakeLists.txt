floe_add_benchmark(control_bench
  SOURCES control_bench.cpp
  LIBS floe_control)

# The gain-tuning program (closed-loop sweeps against the model); built with
# the benchmarks, never run by ctest.
if(TARGET floe_vehicle AND FLOE_BUILD_BENCHMARKS)
  add_executable(control_tune control_tune.cpp)
  target_include_directories(control_tune PRIVATE ${FLOE_SOURCE_DIR}/test/unit/control)
  target_link_libraries(control_tune PRIVATE floe_control floe_vehicle floe_warnings)
endif()
