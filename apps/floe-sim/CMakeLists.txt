add_executable(floe-sim sim_process.cpp)
target_link_libraries(floe-sim PRIVATE floe_sim_link floe_warnings)
