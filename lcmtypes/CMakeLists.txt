# The floe message set (package floe_msgs): C++ headers and a Java jar (for
# lcm-spy) generated from the same list into the build tree.
file(GLOB floe_lcm_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
floe_lcm_generate(TARGET floe_msgs PACKAGE floe_msgs JAR floe_msgs FILES ${floe_lcm_files})
set(FLOE_MSGS_JAR ${floe_msgs_JAR} PARENT_SCOPE)
