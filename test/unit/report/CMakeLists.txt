# Survey products of a GP map (report/science.hpp): dense references, calibration.
floe_add_unit_test(science_unit_tests SOURCES science_test.cpp LIBS floe_science)
