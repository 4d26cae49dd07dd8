add_library(floe_vehicle
  config.cpp
  envelope.cpp
  integrator.cpp
  remus100.cpp
  replay.cpp)
target_include_directories(floe_vehicle PUBLIC ${FLOE_SOURCE_DIR}/include)
target_link_libraries(floe_vehicle
  PUBLIC floe_core Eigen3::Eigen
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunnonlinsolfixedpoint floe_warnings)
