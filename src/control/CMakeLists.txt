# Guidance and low-level control. Knows nothing of the vehicle model (it uses
# floe::core::MotionState / ActuatorCommand), of LCM or of clocks.
add_library(floe_control
  autopilot.cpp
  config.cpp
  guidance.cpp
  pid.cpp
  reference.cpp)
target_include_directories(floe_control PUBLIC ${FLOE_SOURCE_DIR}/include)
target_link_libraries(floe_control PUBLIC floe_core Eigen3::Eigen PRIVATE floe_warnings)

# The closed-loop envelope flies the vehicle model with this library's
# guidance and autopilot: a separate target, so floe_control itself stays
# free of the model.
if(TARGET floe_vehicle)
  add_library(floe_control_envelope envelope.cpp)
  target_link_libraries(floe_control_envelope PUBLIC floe_control floe_vehicle PRIVATE floe_warnings)
endif()
