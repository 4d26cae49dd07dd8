add_executable(floe-ltp ltp_process.cpp)
target_link_libraries(floe-ltp PRIVATE floe_planner_link floe_gp_link floe_small_alloc floe_warnings)
