floe_add_unit_test(report_unit_tests
  SOURCES actuators_test.cpp
  LIBS floe_report)

# Survey products of a GP map (report/science.hpp): dense references, calibration.
floe_add_unit_test(science_unit_tests SOURCES science_test.cpp LIBS floe_science)

# `floe science` end to end (needs the floe tool built).
floe_add_unit_test(science_cli_tests SOURCES science_cli_test.cpp LIBS floe_science floe_gp)
if(TARGET floe)
  add_dependencies(science_cli_tests floe)
endif()
