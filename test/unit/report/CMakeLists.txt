floe_add_unit_test(report_unit_tests
  SOURCES actuators_test.cpp
  LIBS floe_report)
