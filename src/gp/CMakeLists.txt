add_library(floe_gp
  gaussian_process.cpp
  config.cpp
  fit.cpp
  grid.cpp
  linalg.cpp
  load.cpp
  predict_kernels.cpp)
# Its AVX-512 and generic paths must do the same operations (no fused
# multiply-add the source does not spell out): see predict_kernels.hpp.
set_source_files_properties(predict_kernels.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_include_directories(floe_gp PUBLIC ${FLOE_SOURCE_DIR}/include)
target_link_libraries(floe_gp PUBLIC floe_core Eigen3::Eigen PRIVATE NLopt::nlopt floe_warnings)
