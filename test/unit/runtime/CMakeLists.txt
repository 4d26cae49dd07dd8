floe_add_unit_test(runtime_unit_tests
  SOURCES run_config_test.cpp schedule_test.cpp messages_test.cpp in_process_test.cpp clock_driver_test.cpp delivery_test.cpp supervision_test.cpp log_test.cpp
  LIBS floe_runtime)
if(TARGET floe_gp_link)
  floe_add_unit_test(gp_link_unit_tests SOURCES gp_link_test.cpp LIBS floe_gp_link)
endif()
if(TARGET floe_planner_link)
  floe_add_unit_test(planner_link_unit_tests SOURCES planner_link_test.cpp LIBS floe_planner_link)
endif()
if(TARGET floe_sim_link)
  floe_add_unit_test(sim_link_unit_tests SOURCES sim_link_test.cpp LIBS floe_sim_link)
endif()
