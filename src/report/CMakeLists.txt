# Survey products of a GP map (volume, inventory, peak, exceedance, truth metrics):
# a pure library (gp + world, no LCM) the run products and `floe science` use.
add_library(floe_science science.cpp)
target_link_libraries(floe_science PUBLIC floe_gp floe_world PRIVATE floe_warnings)

# Run products (trajectory, samples, events, GP map error, summary) computed from a run's log.
add_library(floe_report run_products.cpp gp_metrics.cpp actuators.cpp)
target_link_libraries(floe_report PUBLIC floe_runtime floe_world floe_gp_link floe_science PRIVATE floe_warnings)
