floe_add_benchmark(world_bench SOURCES world_bench.cpp LIBS floe_world)
