add_executable(floe-gp gp_process.cpp)
target_link_libraries(floe-gp PRIVATE floe_gp_link floe_warnings)
