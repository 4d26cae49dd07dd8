add_library(floe_core
  args.cpp
  config.cpp
  csv.cpp
  json.cpp
  input_text.cpp
  task_team.cpp)
target_include_directories(floe_core PUBLIC ${FLOE_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(floe_core PUBLIC Eigen3::Eigen ${FLOE_YAML_TARGET} Threads::Threads PRIVATE floe_warnings)

# The small-block operator new/delete (small_alloc.cpp), as objects so that an
# executable linking it always gets the replacement.
add_library(floe_small_alloc OBJECT small_alloc.cpp)
target_link_libraries(floe_small_alloc PRIVATE floe_warnings)
