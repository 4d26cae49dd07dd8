floe_add_unit_test(gp_unit_tests
  SOURCES gp_predict_test.cpp gp_load_test.cpp gp_incremental_test.cpp gp_fit_test.cpp gp_linalg_test.cpp gp_config_test.cpp gp_reuse_test.cpp
  LIBS floe_gp)
# The kernel test reaches into the library's private header.
target_include_directories(gp_unit_tests PRIVATE ${FLOE_SOURCE_DIR}/src/gp)

# `floe gp` end to end (needs the floe tool built).
floe_add_unit_test(gp_cli_tests
  SOURCES gp_cli_test.cpp
  LIBS floe_gp)
if(TARGET floe)
  add_dependencies(gp_cli_tests floe)
endif()

# Steady-state predictions allocate nothing (interposes malloc: own executable).
floe_add_unit_test(gp_alloc_tests
  SOURCES gp_alloc_test.cpp
  LIBS floe_gp)
