# floe_foxglove_generate(TARGET <name> OUT <dir> FILES a.lcm b.lcm ...)
#
# What the Foxglove tools (scripts/floe_foxglove) need of a message set,
# generated into <dir> at build time: lcm-gen's Python classes (<dir>/python,
# used to decode) and one JSON Schema per struct with the .lcm comments as
# descriptions (<dir>/jsonschema, <dir>/types.json; scripts/floe_foxglove/
# gen_schemas.py). A type added to the list shows up in the export and the live
# bridge without a change to their code. Nothing is written into the source tree.
find_program(FLOE_GEN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FLOE_GEN_PYTHON)
  find_program(FLOE_GEN_PYTHON python3)
endif()
floe_require(FLOE_GEN_PYTHON "python3" python3)
set(FLOE_FOXGLOVE_DIR ${CMAKE_CURRENT_LIST_DIR}/../scripts/floe_foxglove CACHE INTERNAL "scripts/floe_foxglove")

function(floe_foxglove_generate)
  cmake_parse_arguments(ARG "" "TARGET;OUT" "FILES" ${ARGN})
  set(lcm_files "")
  foreach(f ${ARG_FILES})
    get_filename_component(abs ${f} ABSOLUTE)
    list(APPEND lcm_files ${abs})
  endforeach()
  set(stamp ${ARG_OUT}/types.json)
  add_custom_command(
    OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${ARG_OUT}/python
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ARG_OUT}/python
    COMMAND ${LCM_GEN_EXECUTABLE} -p --ppath ${ARG_OUT}/python ${lcm_files}
    COMMAND ${FLOE_GEN_PYTHON} ${FLOE_FOXGLOVE_DIR}/gen_schemas.py --out ${ARG_OUT} ${lcm_files}
    DEPENDS ${lcm_files} ${FLOE_FOXGLOVE_DIR}/gen_schemas.py ${FLOE_FOXGLOVE_DIR}/lcmdef.py
    COMMENT "lcm-gen Python and JSON Schemas for Foxglove (${ARG_TARGET})"
    VERBATIM)
  add_custom_target(${ARG_TARGET} ALL DEPENDS ${stamp})
endfunction()
