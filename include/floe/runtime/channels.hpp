// Every LCM channel of a floe run, with its message type, in one place.
//
// A Channel<Msg> names a channel and fixes the type carried on it, so
// Process::subscribe(channel, handler) and Process::publishes(channel) fail to
// compile for a misspelt channel or the wrong message type instead of quietly
// opening a new channel. Rates are the paper mission's (config/under_ice.yaml).
#pragma once

#include <floe_msgs/actuator_command_t.hpp>
#include <floe_msgs/chla_index_t.hpp>
#include <floe_msgs/chla_request_t.hpp>
#include <floe_msgs/chla_sample_t.hpp>
#include <floe_msgs/gp_map_t.hpp>
#include <floe_msgs/gp_model_t.hpp>
#include <floe_msgs/gp_request_t.hpp>
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/process_status_t.hpp>
#include <floe_msgs/resend_request_t.hpp>
#include <floe_msgs/resend_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>
#include <floe_msgs/safety_status_t.hpp>
#include <floe_msgs/tick_done_t.hpp>
#include <floe_msgs/tick_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

namespace floe::runtime {

template <class Msg>
struct Channel {
  using Message = Msg;
  const char* name;
};

namespace channels {
// The clock protocol and supervision (runtime).
inline constexpr Channel<floe_msgs::tick_t> kTick{"FLOE_TICK"};
inline constexpr Channel<floe_msgs::tick_done_t> kTickDone{"FLOE_TICK_DONE"};
inline constexpr Channel<floe_msgs::process_status_t> kStatus{"FLOE_STATUS"};        // every process, 1 Hz + changes
inline constexpr Channel<floe_msgs::mission_event_t> kMissionEvent{"MISSION_EVENT"};  // safety, planner, end of mission
// Lockstep delivery (runtime/delivery.hpp): announced messages asked for and sent again.
inline constexpr Channel<floe_msgs::resend_request_t> kResendRequest{"FLOE_RESEND_REQUEST"};
inline constexpr Channel<floe_msgs::resend_t> kResend{"FLOE_RESEND"};
// floe-sim
inline constexpr Channel<floe_msgs::vehicle_state_t> kVehicleState{"VEHICLE_STATE"};  // navigation solution, 20 Hz
inline constexpr Channel<floe_msgs::vehicle_state_t> kVehicleTruth{"VEHICLE_TRUTH"};  // true state, 20 Hz
inline constexpr Channel<floe_msgs::chla_sample_t> kChlaSample{"CHLA_SAMPLE"};        // 0.2 Hz
inline constexpr Channel<floe_msgs::chla_request_t> kChlaRequest{"CHLA_REQUEST"};     // floe-gp: samples again
inline constexpr Channel<floe_msgs::chla_index_t> kChlaIndex{"CHLA_INDEX"};           // samples taken so far, 1 Hz
inline constexpr Channel<floe_msgs::ice_altitude_t> kIceAltitude{"ICE_ALTITUDE"};     // DVL, 1 Hz
inline constexpr Channel<floe_msgs::ridge_detections_t> kRidgeDetections{"RIDGE_DETECTIONS"};  // 1 Hz
inline constexpr Channel<floe_msgs::safety_status_t> kSafetyStatus{"SAFETY_STATUS"};  // 1 Hz
// floe-control
inline constexpr Channel<floe_msgs::actuator_command_t> kActuatorCommand{"ACTUATOR_COMMAND"};  // 20 Hz
// floe-gp
inline constexpr Channel<floe_msgs::gp_model_t> kGpModel{"GP_MODEL"};  // deltas at 5 Hz, snapshots
inline constexpr Channel<floe_msgs::gp_map_t> kGpMap{"GP_MAP"};        // every map_period
inline constexpr Channel<floe_msgs::gp_request_t> kGpRequest{"GP_REQUEST"};  // a replica asks for a snapshot
// floe-ltp, floe-stp
inline constexpr Channel<floe_msgs::plan_t> kLtpPlan{"LTP_PLAN"};                                  // 0.5 Hz
inline constexpr Channel<floe_msgs::plan_t> kStpPlan{"STP_PLAN"};                                  // 5 Hz
inline constexpr Channel<floe_msgs::planner_reference_t> kPlannerReference{"PLANNER_REFERENCE"};  // 5 Hz
}  // namespace channels

// Raw channels of the launcher's recording (no floe type).
inline constexpr const char* kLoggerProbeChannel = "FLOE_LOGGER_PROBE";
inline constexpr const char* kLoggerEndChannel = "FLOE_LOGGER_END";

// The names as plain strings, for code that matches channels by name.
inline constexpr const char* kTickChannel = channels::kTick.name;
inline constexpr const char* kTickDoneChannel = channels::kTickDone.name;
inline constexpr const char* kStatusChannel = channels::kStatus.name;
inline constexpr const char* kEventChannel = channels::kMissionEvent.name;

}  // namespace floe::runtime
