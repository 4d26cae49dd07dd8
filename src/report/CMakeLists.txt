# Run products (trajectory, samples, events, GP map error, summary) computed from a run's log.
add_library(floe_report run_products.cpp gp_metrics.cpp actuators.cpp)
target_link_libraries(floe_report PUBLIC floe_runtime floe_world floe_gp_link PRIVATE floe_warnings)
