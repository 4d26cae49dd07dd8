// floe-control: constant-bearing guidance and PID autopilot (paper Section 3.4).
//
//   control: {...}   # control::load_control_config (control/config.hpp): rate,
//                    # state_max_age, guidance, autopilot, reference, failsafe
//
// Tracks the planner position p̌(t) with velocity v̌(t): from PLANNER_REFERENCE
// (floe-stp), advanced to the control time along the planner's arc (its
// input's pitch and yaw rates, control::advance), or from a scripted
// trajectory. Until both a vehicle state and a reference have arrived it
// commands nothing (propeller stopped, fins centred).
//
// With the planner as source, control::FailsafeSupervisor (failsafe.hpp) owns
// the reference: past its age limit (control.failsafe.reference_max_age, from
// the STP's rate, or the span of the STP plan the reference carries, which it
// follows through lost references) the planner reference is stale and the under-ice failsafe
// flies instead - level off below the ice margin (the deepest safe depth when
// the DVL's draft is stale or unknown), loiter clear of the ridges and inside
// the box - until fresh references return and it hands back over
// handback_time. Every engagement and release is a MISSION_EVENT (FAULT when
// it engages). A vehicle state older than its age limit (control.state_max_age,
// from floe-sim's 20 Hz) or not finite gets centred fins and a stopped propeller.
#include <floe_msgs/actuator_command_t.hpp>
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <cmath>
#include <memory>
#include <optional>

#include "floe/control/config.hpp"
#include "floe/control/failsafe.hpp"
#include "floe/core/input_age.hpp"
#include "floe/world/world.hpp"
#include "floe/runtime/convert.hpp"
#include "floe/runtime/process.hpp"

namespace {

namespace channels = floe::runtime::channels;
using floe::runtime::Process;
using floe::runtime::ProcessContext;
using floe::runtime::utime_to_seconds;

class ControlProcess : public Process {
 public:
  explicit ControlProcess(const ProcessContext& ctx) : Process(ctx) {
    auto r = section();
    floe::control::load_control_config(r, config_);  // every key of the block
    const std::int64_t period = floe::runtime::period_for_rate(r, "rate", config_.rate, run_config().clock);
    try {
      guidance_ = std::make_unique<floe::control::ConstantBearingGuidance>(config_.guidance);
      autopilot_ = std::make_unique<floe::control::Autopilot>(config_.autopilot);
      if (config_.reference.source == floe::control::ReferenceSource::scripted) {
        scripted_ = std::make_unique<floe::control::ScriptedReference>(config_.reference.scripted);
      } else {
        floe::world::WorldConfig world;  // the box and the known ridges; the canopy is not needed
        floe::world::load_world_config(document().optional_section("world"), world);
        supervisor_ = std::make_unique<floe::control::FailsafeSupervisor>(config_.failsafe, world.box, world.ridges, 0.0);
      }
    } catch (const std::invalid_argument& e) {
      throw floe::core::ConfigError(r.file() + ": " + name() + ": expected a consistent control block, got: " + e.what());
    }
    // Waiting for the first vehicle state is not a fault within the startup grace.
    state_age_ = std::make_unique<floe::core::InputAge>("vehicle state", config_.state_max_age, 0.0,
                                                        config_.failsafe.startup_grace);
    subscribe(channels::kVehicleState, [this](const floe_msgs::vehicle_state_t& m) {
      state_ = m;
      state_age_->stamp(utime_to_seconds(m.utime), utime_to_seconds(now()));
    });
    if (supervisor_) {
      subscribe(channels::kPlannerReference, [this](const floe_msgs::planner_reference_t& m) {
        floe::control::Reference ref;
        for (int i = 0; i < 3; ++i) {
          ref.position[i] = m.position[i];
          ref.velocity[i] = m.velocity[i];
        }
        ref.pitch_rate = m.input[1];  // the STP input in force: the reference is advanced along its arc
        ref.yaw_rate = m.input[2];
        ref.horizon_dt = m.horizon_dt;  // and then along the STP's plan if the next references are late
        for (const auto& input : m.horizon_input) ref.horizon.emplace_back(input[0], input[1], input[2]);
        if (!supervisor_->planner_reference(utime_to_seconds(m.utime), ref, utime_to_seconds(now())))
          warn("planner reference refused (not finite, out of order or stamped ahead of now)");
      });
      subscribe(channels::kIceAltitude, [this](const floe_msgs::ice_altitude_t& m) {
        const double draft = m.vehicle_depth - m.altitude;  // t_ice (m); no return or not finite: unknown
        if (m.valid && std::isfinite(draft))
          supervisor_->ice_draft(utime_to_seconds(m.utime), draft, utime_to_seconds(now()));
      });
    }
    actuator_command_out_ = publishes(channels::kActuatorCommand);
    add_task("control", config_.rate, period, [this, period](std::int64_t t) { control(t, utime_to_seconds(period)); });
  }

 private:
  // The vehicle state when it is usable: finite and within its age limit.
  std::optional<floe::core::MotionState> usable_state(double t) {
    std::optional<floe::core::MotionState> usable;
    if (state_) {
      const floe::core::MotionState s = floe::runtime::to_motion_state(*state_);
      if (s.eta.allFinite() && s.nu.allFinite() && !state_age_->at(t).stale()) usable = s;
    }
    const bool unusable = !usable && state_age_->at(t).stale();
    if (unusable != state_unusable_) {
      state_unusable_ = unusable;
      publish_event(unusable ? floe_msgs::mission_event_t::FAULT : floe_msgs::mission_event_t::INFO,
                    unusable ? floe_msgs::mission_event_t::SEV_WARNING : floe_msgs::mission_event_t::SEV_INFO,
                    unusable ? "control: the vehicle state is stale or not finite: fins centred, propeller stopped"
                             : "control: the vehicle state is fresh again");
    }
    return usable;
  }

  // The reference to track at t: scripted, or the supervisor's (planner, failsafe, hand-back).
  std::optional<floe::control::Reference> reference_at(double t, const floe::core::MotionState& s) {
    if (scripted_) return scripted_->at(t);
    const auto out = supervisor_->update(t, s);
    using Mode = floe::control::FailsafeSupervisor::Mode;
    for (const auto& e : out.events)
      publish_event(e.to == Mode::failsafe ? floe_msgs::mission_event_t::FAULT : floe_msgs::mission_event_t::INFO,
                    e.to == Mode::failsafe ? floe_msgs::mission_event_t::SEV_WARNING : floe_msgs::mission_event_t::SEV_INFO,
                    "control: " + e.text);
    return out.reference;
  }

  void control(std::int64_t t, double dt) {
    floe_msgs::actuator_command_t m{};
    m.utime = t;
    const double ts = utime_to_seconds(t);
    const std::optional<floe::core::MotionState> state = usable_state(ts);
    const auto ref = state ? reference_at(ts, *state) : std::nullopt;
    if (state && ref) {
      const floe::core::MotionState& s = *state;
      if (!started_) {
        guidance_->reset(s.eta[5]);  // hold the vehicle's own heading until guidance has a direction
        started_ = true;
      }
      const auto g = guidance_->update(s.eta.head<3>(), ref->position, ref->velocity, dt);
      const auto cmd = autopilot_->update(s, g, dt);
      m.rudder_rad = cmd.rudder_rad;
      m.stern_rad = cmd.stern_rad;
      m.rpm = cmd.rpm;
      m.desired_speed = g.speed;
      m.desired_pitch = g.pitch;
      m.desired_heading = g.heading;
      m.active = true;
      for (int i = 0; i < 3; ++i) {
        m.position_error[i] = g.position_error[i];
        m.reference_position[i] = ref->position[i];
        m.reference_velocity[i] = ref->velocity[i];
      }
    }
    actuator_command_out_.publish(m);
  }

  floe::control::ControlConfig config_;
  std::unique_ptr<floe::control::ConstantBearingGuidance> guidance_;
  std::unique_ptr<floe::control::Autopilot> autopilot_;
  std::unique_ptr<floe::control::ScriptedReference> scripted_;
  std::unique_ptr<floe::control::FailsafeSupervisor> supervisor_;  // with the planner as source
  std::optional<floe_msgs::vehicle_state_t> state_;
  std::unique_ptr<floe::core::InputAge> state_age_;
  bool state_unusable_ = false;
  bool started_ = false;
  floe::runtime::Publisher<floe_msgs::actuator_command_t> actuator_command_out_;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<ControlProcess>(
      argc, argv, "floe-control", "Constant-bearing guidance and PID autopilot: planner reference -> actuator commands.");
}
