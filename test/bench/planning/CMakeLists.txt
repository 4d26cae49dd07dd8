if(TARGET floe_planning)
  # Solve-time benchmarks (Google Benchmark).
  floe_add_benchmark(planning_bench SOURCES planning_bench.cpp LIBS floe_planning)
  # FrontalLdlt factor / solve on generated KKT-like chains.
  floe_add_benchmark(frontal_ldlt_bench SOURCES frontal_ldlt_bench.cpp LIBS floe_planning)
  # Multistart hit rate against a wide random search on generated problems.
  floe_add_benchmark(planning_multistart_eval SOURCES multistart_eval.cpp LIBS floe_planning)
endif()
