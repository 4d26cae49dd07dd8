floe_add_benchmark(gp_bench
  SOURCES gp_bench.cpp
  LIBS floe_gp)

# Not a benchmark: prints the accuracy table behind the jitter default.
add_executable(gp_numerics_study gp_numerics_study.cpp)
target_link_libraries(gp_numerics_study PRIVATE floe_gp floe_warnings)
target_include_directories(gp_numerics_study PRIVATE ${FLOE_SOURCE_DIR}/test/unit/gp)
