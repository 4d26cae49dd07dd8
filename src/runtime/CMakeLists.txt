# The only layer that knows LCM and clocks.
add_library(floe_runtime
  clock_driver.cpp
  delivery.cpp
  lockstep_master.cpp
  lockstep_participant.cpp
  process.cpp
  realtime_loop.cpp
  run_config.cpp
  schedule.cpp
  supervision.cpp)
target_link_libraries(floe_runtime PUBLIC floe_core floe_msgs ${FLOE_LCM_TARGET} PRIVATE floe_warnings)
target_sources(floe_runtime PRIVATE launcher.cpp)
target_sources(floe_runtime PRIVATE log.cpp)

# GP model distribution (master and replica sides), for floe-gp, the planners and the report.
if(TARGET floe_gp)
  add_library(floe_gp_link gp_link.cpp)
  target_link_libraries(floe_gp_link PUBLIC floe_runtime floe_gp PRIVATE floe_warnings)
endif()

# floe-sim's runtime side (sim block, injected sensor faults, the Chla archive).
if(TARGET floe_world AND TARGET floe_vehicle)
  add_library(floe_sim_link sim_link.cpp)
  target_link_libraries(floe_sim_link PUBLIC floe_runtime floe_world floe_vehicle PRIVATE floe_warnings)
endif()

# What floe-ltp and floe-stp share (planner block, message conversions).
if(TARGET floe_planning)
  add_library(floe_planner_link planner_link.cpp)
  target_link_libraries(floe_planner_link PUBLIC floe_runtime floe_planning floe_world PRIVATE floe_warnings)
endif()
