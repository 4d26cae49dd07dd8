floe_add_benchmark(vehicle_bench SOURCES vehicle_bench.cpp LIBS floe_vehicle)
