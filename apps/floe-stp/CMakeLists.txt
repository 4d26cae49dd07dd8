add_executable(floe-stp stp_process.cpp)
target_link_libraries(floe-stp PRIVATE floe_planner_link floe_small_alloc floe_warnings)
