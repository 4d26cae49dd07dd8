# Each subcommand is a cmd_*.cpp in this folder; it registers itself with
# FLOE_COMMAND (command.hpp). Link the libraries the commands need.
file(GLOB floe_command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(floe main.cpp ${floe_command_sources})
target_include_directories(floe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(floe PRIVATE floe_core floe_warnings)
foreach(lib floe_world floe_vehicle floe_control floe_gp floe_planning floe_runtime)
  if(TARGET ${lib})
    target_link_libraries(floe PRIVATE ${lib})
  endif()
endforeach()
