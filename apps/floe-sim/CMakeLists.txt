add_executable(floe-sim sim_process.cpp)
target_link_libraries(floe-sim PRIVATE floe_runtime floe_vehicle floe_world floe_warnings)
