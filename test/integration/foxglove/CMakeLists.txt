# Foxglove/MCAP (issue 18): floe export --mcap and floe foxglove. The Python
# checks run with the project virtual environment (scripts/setup).
set(venv_python ${FLOE_SOURCE_DIR}/.venv/bin/python)

# The floe types plus a test-only type, generated like lcmtypes/ is.
file(GLOB foxglove_test_lcm ${FLOE_SOURCE_DIR}/lcmtypes/*.lcm ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/*.lcm)
floe_foxglove_generate(TARGET foxglove_test_types OUT ${CMAKE_CURRENT_BINARY_DIR}/gen FILES ${foxglove_test_lcm})

floe_add_netns_test(foxglove.export_300s
  COMMAND ${venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/export_test.py --gen-dir ${FLOE_FOXGLOVE_GEN_DIR} TIMEOUT 300)
floe_add_netns_test(foxglove.live_bridge
  COMMAND ${venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/bridge_test.py --gen-dir ${FLOE_FOXGLOVE_GEN_DIR} TIMEOUT 300)
add_test(NAME foxglove.new_lcm_type
  COMMAND ${venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/new_type_test.py --gen-dir ${CMAKE_CURRENT_BINARY_DIR}/gen
          --floe-gen-dir ${FLOE_FOXGLOVE_GEN_DIR})
set_tests_properties(foxglove.new_lcm_type PROPERTIES LABELS "integration" TIMEOUT 120
  ENVIRONMENT "FLOE_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FLOE_SOURCE_DIR=${FLOE_SOURCE_DIR}")

# The layout in the repo is the one scripts/floe_foxglove/layout.py writes.
add_test(NAME foxglove.layout_in_sync
  COMMAND ${venv_python} ${FLOE_SOURCE_DIR}/scripts/floe_foxglove/layout.py --check)
set_tests_properties(foxglove.layout_in_sync PROPERTIES LABELS "integration" TIMEOUT 60)

# The live bridge's buffer stays bounded while its converter is paused.
add_test(NAME foxglove.bridge_drops_when_behind
  COMMAND ${venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/relay_test.py --gen-dir ${FLOE_FOXGLOVE_GEN_DIR})
set_tests_properties(foxglove.bridge_drops_when_behind PROPERTIES LABELS "integration" TIMEOUT 180
  ENVIRONMENT "FLOE_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FLOE_SOURCE_DIR=${FLOE_SOURCE_DIR}")

# The compiled LCM -> JSON writer equals the general path, for every layout.
add_test(NAME foxglove.compiled_json
  COMMAND ${venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/lcmjson_test.py --gen-dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
set_tests_properties(foxglove.compiled_json PROPERTIES LABELS "integration" TIMEOUT 120
  ENVIRONMENT "FLOE_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FLOE_SOURCE_DIR=${FLOE_SOURCE_DIR}")
