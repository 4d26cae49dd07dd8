add_executable(floe-fixture main.cpp)
target_link_libraries(floe-fixture PRIVATE floe_runtime floe_warnings)
