floe_add_unit_test(vehicle_unit_tests
  SOURCES remus100_test.cpp integrator_test.cpp cli_config_test.cpp allocation_test.cpp envelope_test.cpp
  LIBS floe_vehicle)
# The CLI tests run the real binary.
if(TARGET floe)
  add_dependencies(vehicle_unit_tests floe)
endif()
