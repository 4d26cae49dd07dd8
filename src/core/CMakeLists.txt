add_library(floe_core
  args.cpp
  busy_load.cpp
  config.cpp
  csv.cpp
  json.cpp
  input_text.cpp
  task_team.cpp)
target_include_directories(floe_core PUBLIC ${FLOE_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(floe_core PUBLIC Eigen3::Eigen ${FLOE_YAML_TARGET} Threads::Threads PRIVATE floe_warnings)
