// floe-control: constant-bearing guidance and PID autopilot (paper Section 3.4).
//
//   control:
//     rate: 20                  # Hz
//     guidance: {...}           # control::load_guidance_params
//     autopilot: {...}          # control::load_autopilot_gains
//     reference: {source: planner | scripted, scripted: {...}}
//
// Tracks the planner position p̌(t) with velocity v̌(t): from PLANNER_REFERENCE
// (floe-stp), extrapolated along v̌ to the control time, or from a scripted
// trajectory. Until both a vehicle state and a reference have arrived it
// commands nothing (propeller stopped, fins centred).
#include <floe_msgs/actuator_command_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <memory>
#include <optional>

#include "floe/control/config.hpp"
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
    double rate = 20.0;
    const std::int64_t period = floe::runtime::read_rate(r, "rate", rate, run_config().clock);
    floe::control::load_control_config(r, config_);
    try {
      guidance_ = std::make_unique<floe::control::ConstantBearingGuidance>(config_.guidance);
      autopilot_ = std::make_unique<floe::control::Autopilot>(config_.autopilot);
      if (config_.reference.source == floe::control::ReferenceSource::scripted)
        scripted_ = std::make_unique<floe::control::ScriptedReference>(config_.reference.scripted);
    } catch (const std::invalid_argument& e) {
      throw floe::core::ConfigError(r.file() + ": " + name() + ": expected a consistent control block, got: " + e.what());
    }
    subscribe(channels::kVehicleState, [this](const floe_msgs::vehicle_state_t& m) { state_ = m; });
    if (!scripted_)
      subscribe(channels::kPlannerReference, [this](const floe_msgs::planner_reference_t& m) { reference_ = m; });
    actuator_command_out_ = publishes(channels::kActuatorCommand);
    add_task("control", rate, period, [this, period](std::int64_t t) { control(t, utime_to_seconds(period)); });
  }

 private:
  std::optional<floe::control::Reference> reference_at(std::int64_t t) const {
    const double ts = utime_to_seconds(t);
    if (scripted_) return scripted_->at(ts);
    if (!reference_) return std::nullopt;
    floe::control::Reference ref;
    const double age = ts - utime_to_seconds(reference_->utime);
    for (int i = 0; i < 3; ++i) {
      ref.velocity[i] = reference_->velocity[i];
      ref.position[i] = reference_->position[i] + reference_->velocity[i] * age;
    }
    return ref;
  }

  void control(std::int64_t t, double dt) {
    floe_msgs::actuator_command_t m{};
    m.utime = t;
    const auto ref = reference_at(t);
    if (state_ && ref) {
      const floe::core::MotionState s = floe::runtime::to_motion_state(*state_);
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
  std::optional<floe_msgs::vehicle_state_t> state_;
  std::optional<floe_msgs::planner_reference_t> reference_;
  bool started_ = false;
  floe::runtime::Publisher<floe_msgs::actuator_command_t> actuator_command_out_;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<ControlProcess>(
      argc, argv, "floe-control", "Constant-bearing guidance and PID autopilot: planner reference -> actuator commands.");
}
