# Run products (trajectory, samples, events, summary) computed from a run's log.
add_library(floe_report run_products.cpp)
target_link_libraries(floe_report PUBLIC floe_runtime floe_world PRIVATE floe_warnings)
