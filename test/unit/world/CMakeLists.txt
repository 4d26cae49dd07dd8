floe_add_unit_test(world_unit_tests
  SOURCES
    random_test.cpp
    ice_test.cpp
    terrain_stats_test.cpp
    ridge_chla_test.cpp
    sensors_test.cpp
    safety_test.cpp
    world_config_test.cpp
    campaign_test.cpp
  LIBS floe_world)
