add_library(floe_core
  args.cpp
  config.cpp
  csv.cpp
  json.cpp)
target_include_directories(floe_core PUBLIC ${FLOE_SOURCE_DIR}/include)
target_link_libraries(floe_core PUBLIC Eigen3::Eigen ${FLOE_YAML_TARGET} PRIVATE floe_warnings)
