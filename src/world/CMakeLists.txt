add_library(floe_world
  box.cpp
  campaign.cpp
  chla.cpp
  fractal.cpp
  ice.cpp
  ridge.cpp
  safety.cpp
  sensors.cpp
  world.cpp)
target_include_directories(floe_world PUBLIC ${FLOE_SOURCE_DIR}/include)
target_link_libraries(floe_world PUBLIC floe_core Eigen3::Eigen PRIVATE floe_warnings)
