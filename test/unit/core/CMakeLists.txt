floe_add_unit_test(core_unit_tests
  SOURCES config_test.cpp csv_json_test.cpp strict_input_test.cpp task_team_test.cpp
  LIBS floe_core)
floe_add_unit_test(small_alloc_tests
  SOURCES small_alloc_test.cpp
  LIBS floe_small_alloc)
