# Each subcommand is a cmd_*.cpp in this folder; it registers itself with
# FLOE_COMMAND (command.hpp). Link the libraries the commands need.
file(GLOB floe_command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(floe main.cpp ${floe_command_sources})
target_include_directories(floe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(floe PRIVATE floe_core floe_small_alloc floe_warnings)
foreach(lib floe_world floe_vehicle floe_control floe_gp floe_planning floe_runtime floe_report)
  if(TARGET ${lib})
    target_link_libraries(floe PRIVATE ${lib})
  endif()
endforeach()

# floe spy: lcm.spy.Spy with lcm.jar, jchart2d.jar and the floe message jar;
# floe_tools.jar holds SpyDump (floe spy --dump) and ListTypes (floe spy --list-types).
set(tools_classes ${CMAKE_CURRENT_BINARY_DIR}/tools_classes)
set(tools_jar ${CMAKE_CURRENT_BINARY_DIR}/floe_tools.jar)
add_custom_command(
  OUTPUT ${tools_jar}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${tools_classes}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${tools_classes}
          ${CMAKE_CURRENT_SOURCE_DIR}/java/floe/tools/SpyDump.java ${CMAKE_CURRENT_SOURCE_DIR}/java/floe/tools/ListTypes.java
  COMMAND ${Java_JAR_EXECUTABLE} cf ${tools_jar} -C ${tools_classes} .
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/java/floe/tools/SpyDump.java ${CMAKE_CURRENT_SOURCE_DIR}/java/floe/tools/ListTypes.java
  VERBATIM)
add_custom_target(floe_tools_jar ALL DEPENDS ${tools_jar})
get_property(floe_msgs_jar GLOBAL PROPERTY FLOE_MSGS_JAR)
target_compile_definitions(floe PRIVATE
  FLOE_MSGS_JAR="${floe_msgs_jar}" FLOE_TOOLS_JAR="${tools_jar}"
  FLOE_LCM_JAR="${LCM_JAR}" FLOE_JCHART2D_JAR="${JCHART2D_JAR}"
  FLOE_JAVA="${Java_JAVA_EXECUTABLE}")
add_dependencies(floe floe_tools_jar floe_msgs_jar)

# floe report draws its figures with Debian's python3 and python3-matplotlib.
find_program(FLOE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FLOE_PYTHON)
  find_program(FLOE_PYTHON python3)
endif()
target_compile_definitions(floe PRIVATE FLOE_PYTHON="${FLOE_PYTHON}" FLOE_REPORT_SCRIPT="${FLOE_SOURCE_DIR}/scripts/floe_report.py")

# floe campaign: each mission runs under scripts/netns-run; the report draws with scripts/campaign-figures.
target_compile_definitions(floe PRIVATE FLOE_NETNS_RUN="${FLOE_SOURCE_DIR}/scripts/netns-run"
  FLOE_CAMPAIGN_FIGURES="${FLOE_SOURCE_DIR}/scripts/campaign-figures")
