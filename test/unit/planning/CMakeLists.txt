# The planners need the GP library for the LTP (floe_planning links it); the
# whole suite is skipped at configure time while floe_gp does not exist.
if(TARGET floe_gp AND TARGET floe_planning)
  floe_add_unit_test(planning_unit_tests
    SOURCES config_test.cpp model_test.cpp nlp_test.cpp frontal_ldlt_test.cpp solve_test.cpp planners_test.cpp plan_cli_test.cpp
            spread_starts_test.cpp lawnmower_test.cpp orchestration_test.cpp warm_start_test.cpp
    LIBS floe_planning floe_small_alloc)  # the allocator the planner executables use
  # plan_cli_test runs FLOE_BIN_DIR/floe (built by the default target).
else()
  message(STATUS "planning tests skipped: floe_gp is not built")
endif()
