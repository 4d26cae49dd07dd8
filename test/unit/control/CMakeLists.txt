floe_add_unit_test(control_unit_tests
  SOURCES guidance_test.cpp pid_test.cpp autopilot_test.cpp reference_test.cpp config_test.cpp
  LIBS floe_control)

# Closed loop against the REMUS-100 model, only when the vehicle library is
# part of the build (src/ is configured before test/, so the target is known).
if(TARGET floe_vehicle)
  floe_add_unit_test(control_closed_loop_tests
    SOURCES closed_loop_test.cpp
    LIBS floe_control floe_vehicle)
endif()

# The closed-loop envelope and the planner bounds derived from it.
if(TARGET floe_control_envelope)
  floe_add_unit_test(control_envelope_tests
    SOURCES envelope_test.cpp
    LIBS floe_control_envelope)
endif()
