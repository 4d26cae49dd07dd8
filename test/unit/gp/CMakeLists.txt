floe_add_unit_test(gp_unit_tests
  SOURCES gp_predict_test.cpp gp_load_test.cpp gp_incremental_test.cpp
  LIBS floe_gp)
