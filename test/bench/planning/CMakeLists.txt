if(TARGET floe_planning)
  # Solve-time benchmarks (Google Benchmark).
  floe_add_benchmark(planning_bench SOURCES planning_bench.cpp LIBS floe_planning floe_small_alloc)
  # Solve times beside 0, 1, 2 busy processes, thread counts alternated in one run.
  floe_add_benchmark(planning_load_bench SOURCES load_bench.cpp LIBS floe_planning floe_small_alloc)
  # FrontalLdlt factor / solve on generated KKT-like chains.
  floe_add_benchmark(frontal_ldlt_bench SOURCES frontal_ldlt_bench.cpp LIBS floe_planning)
  # Multistart hit rate against a wide random search on generated problems.
  floe_add_benchmark(planning_multistart_eval SOURCES multistart_eval.cpp LIBS floe_planning floe_small_alloc)
  # Per-start data (a wide pool of steered and random guesses) for choosing the multistart guesses.
  floe_add_benchmark(planning_guess_pool SOURCES guess_pool.cpp LIBS floe_planning floe_small_alloc)
endif()
