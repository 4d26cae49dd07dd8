add_library(floe_gp
  gaussian_process.cpp
  config.cpp
  fit.cpp
  grid.cpp
  linalg.cpp
  load.cpp)
target_include_directories(floe_gp PUBLIC ${FLOE_SOURCE_DIR}/include)
target_link_libraries(floe_gp PUBLIC floe_core Eigen3::Eigen PRIVATE NLopt::nlopt floe_warnings)
