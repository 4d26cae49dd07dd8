# floe_lcm_generate(TARGET <name> PACKAGE <pkg> JAR <jarname> FILES a.lcm b.lcm ...)
#
# Generates C++ headers (lcm-gen -x) into <build>/lcmtypes/cpp/<pkg>/ and Java
# sources (lcm-gen -j) compiled into <build>/lcmtypes/<jarname>.jar. <name> is
# an INTERFACE library carrying the include path; <name>_jar builds the jar.
# Nothing generated is written into the source tree.
function(floe_lcm_generate)
  cmake_parse_arguments(ARG "" "TARGET;PACKAGE;JAR" "FILES" ${ARGN})
  set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
  set(java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
  set(class_dir ${CMAKE_CURRENT_BINARY_DIR}/classes)
  set(headers "")
  set(java_sources "")
  set(lcm_files "")
  foreach(f ${ARG_FILES})
    get_filename_component(abs ${f} ABSOLUTE)
    get_filename_component(stem ${f} NAME_WE)
    list(APPEND lcm_files ${abs})
    list(APPEND headers ${cpp_dir}/${ARG_PACKAGE}/${stem}.hpp)
    list(APPEND java_sources ${java_dir}/${ARG_PACKAGE}/${stem}.java)
  endforeach()

  add_custom_command(
    OUTPUT ${headers}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cpp_dir}
    COMMAND ${LCM_GEN_EXECUTABLE} -x --cpp-hpath ${cpp_dir} ${lcm_files}
    DEPENDS ${lcm_files}
    COMMENT "lcm-gen C++ for ${ARG_PACKAGE}"
    VERBATIM)
  add_custom_target(${ARG_TARGET}_cpp DEPENDS ${headers})
  add_library(${ARG_TARGET} INTERFACE)
  target_include_directories(${ARG_TARGET} SYSTEM INTERFACE ${cpp_dir})
  target_link_libraries(${ARG_TARGET} INTERFACE ${FLOE_LCM_TARGET})
  add_dependencies(${ARG_TARGET} ${ARG_TARGET}_cpp)

  set(jar ${CMAKE_CURRENT_BINARY_DIR}/${ARG_JAR}.jar)
  add_custom_command(
    OUTPUT ${jar}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${java_dir} ${class_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${java_dir} ${class_dir}
    COMMAND ${LCM_GEN_EXECUTABLE} -j --jpath ${java_dir} ${lcm_files}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -encoding UTF-8 -cp ${LCM_JAR} -d ${class_dir} ${java_sources}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${jar} -C ${class_dir} .
    DEPENDS ${lcm_files}
    COMMENT "lcm-gen Java and ${ARG_JAR}.jar"
    VERBATIM)
  add_custom_target(${ARG_TARGET}_jar ALL DEPENDS ${jar})
  set(${ARG_TARGET}_JAR ${jar} PARENT_SCOPE)
  set_property(GLOBAL PROPERTY FLOE_MSGS_JAR ${jar})
endfunction()
