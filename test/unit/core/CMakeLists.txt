floe_add_unit_test(core_unit_tests
  SOURCES config_test.cpp csv_json_test.cpp
  LIBS floe_core)
