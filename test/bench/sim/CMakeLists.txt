floe_add_benchmark(sim_bench SOURCES sim_bench.cpp LIBS floe_vehicle floe_world)
