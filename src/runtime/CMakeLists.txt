# The only layer that knows LCM and clocks.
add_library(floe_runtime
  process.cpp
  run_config.cpp)
target_link_libraries(floe_runtime PUBLIC floe_core floe_msgs ${FLOE_LCM_TARGET} PRIVATE floe_warnings)
target_sources(floe_runtime PRIVATE launcher.cpp)
target_sources(floe_runtime PRIVATE log.cpp)
