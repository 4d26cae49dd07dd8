add_executable(floe-control control_process.cpp)
target_link_libraries(floe-control PRIVATE floe_runtime floe_control floe_warnings)
