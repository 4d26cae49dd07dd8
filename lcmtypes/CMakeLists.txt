# The floe message set (package floe_msgs): C++ headers and a Java jar (for
# lcm-spy) generated from the same list into the build tree.
file(GLOB floe_lcm_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
floe_lcm_generate(TARGET floe_msgs PACKAGE floe_msgs JAR floe_msgs FILES ${floe_lcm_files})
set(FLOE_MSGS_JAR ${floe_msgs_JAR} PARENT_SCOPE)

# The same list for the Foxglove tools (floe export --mcap, floe foxglove).
include(FloeFoxglove)
set(FLOE_FOXGLOVE_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/foxglove)
floe_foxglove_generate(TARGET floe_msgs_foxglove OUT ${FLOE_FOXGLOVE_GEN_DIR} FILES ${floe_lcm_files})
set(FLOE_FOXGLOVE_GEN_DIR ${FLOE_FOXGLOVE_GEN_DIR} PARENT_SCOPE)
