// floe-sim: the REMUS-100 on CVODE in the simulated world, its sensors and
// the safety monitor; the lockstep time master of a mission.
//
//   sim:     {...}   # runtime::load_sim_config (runtime/sim_link.hpp): rate, safety_rate,
//                    # stop_on_collision, sensors, safety, watchdog
//   world:   {...}   # shared with the planners and the report
//   vehicle: {...}   # initial state, integrator, current
//
// Each step integrates [t_prev, t] with the command in force over it (the
// latest command stamped before t: zero-order hold from the tick it was
// computed in). Sensors sample the true state at their own rates; the
// injected sensor faults (faults.sensor) and the Chla samples sent again on
// CHLA_REQUEST are runtime::SensorFaultInjector's and runtime::ChlaArchive's.
// With SAFETY_STATUS (safety_rate, and at the end) it publishes CHLA_INDEX,
// the number of samples taken so far, so that a lost last sample is noticed.
#include <floe_msgs/actuator_command_t.hpp>
#include <floe_msgs/chla_index_t.hpp>
#include <floe_msgs/chla_request_t.hpp>
#include <floe_msgs/chla_sample_t.hpp>
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>
#include <floe_msgs/safety_status_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <memory>
#include <string>
#include <utility>

#include "floe/runtime/convert.hpp"
#include "floe/runtime/process.hpp"
#include "floe/runtime/sim_link.hpp"
#include "floe/vehicle/config.hpp"
#include "floe/vehicle/integrator.hpp"
#include "floe/vehicle/watchdog.hpp"
#include "floe/world/safety.hpp"
#include "floe/world/sensors.hpp"
#include "floe/world/world.hpp"

namespace {

namespace channels = floe::runtime::channels;
using floe::runtime::Process;
using floe::runtime::ProcessContext;
using floe::runtime::utime_to_seconds;

std::int8_t event_kind(floe::world::SafetyEventKind k, bool cleared) {
  using E = floe_msgs::mission_event_t;
  switch (k) {
    case floe::world::SafetyEventKind::ClearanceWarning: return cleared ? E::CLEARANCE_CLEARED : E::CLEARANCE_WARNING;
    case floe::world::SafetyEventKind::CollisionIce: return E::COLLISION_ICE;
    case floe::world::SafetyEventKind::CollisionRidge: return E::COLLISION_RIDGE;
    case floe::world::SafetyEventKind::LeftBox: return E::LEFT_BOX;
  }
  return E::INFO;
}

class SimProcess : public Process {
 public:
  explicit SimProcess(const ProcessContext& ctx) : Process(ctx) {
    floe::world::WorldConfig world_cfg;
    floe::world::load_world_config(document().optional_section("world"), world_cfg);
    floe::vehicle::load_vehicle_config(document().optional_section("vehicle"), vehicle_cfg_);
    const auto r = section();
    floe::runtime::load_sim_config(r, config_, vehicle_cfg_.params.rpm_max);  // every key of the block
    const floe::world::SensorConfig& sensors = config_.sensors;
    watchdog_ = std::make_unique<floe::vehicle::ActuatorWatchdog>(config_.watchdog);

    // The world is drawn from the RUN seed (not this process's), so every
    // process and the report rebuild the same canopy.
    world_ = floe::world::build_world(world_cfg, floe::world::world_seed(run_config().seed));
    model_ = std::make_unique<floe::vehicle::Remus100>(vehicle_cfg_.params, vehicle_cfg_.current);
    integrator_ = std::make_unique<floe::vehicle::VehicleIntegrator>(*model_, vehicle_cfg_.integrator,
                                                                     vehicle_cfg_.initial, 0.0);
    monitor_ = std::make_unique<floe::world::SafetyMonitor>(world_, config_.safety);
    chla_ = std::make_unique<floe::world::ChlaSensor>(sensors.chla, seed("chla"));
    dvl_ = std::make_unique<floe::world::Dvl>(sensors.dvl, seed("dvl"));
    ridges_ = std::make_unique<floe::world::RidgeDetector>(sensors.ridges);
    nav_ = std::make_unique<floe::world::NavigationSensor>(sensors.navigation, seed("navigation"));
    faults_ = std::make_unique<floe::runtime::SensorFaultInjector>(run_config().faults.sensor);

    subscribe(channels::kActuatorCommand, [this](const floe_msgs::actuator_command_t& m) {
      floe::core::ActuatorCommand c;
      c.rudder_rad = m.rudder_rad;
      c.stern_rad = m.stern_rad;
      c.rpm = m.rpm;
      if (!watchdog_->command_received(utime_to_seconds(m.utime), c, utime_to_seconds(now())))
        warn("actuator command refused (not finite, out of order or stamped ahead of now)");
    });
    subscribe(channels::kChlaRequest, [this](const floe_msgs::chla_request_t& m) {
      chla_sent_.request(m.from_seq, m.to_seq);
    });
    vehicle_state_out_ = publishes(channels::kVehicleState);
    vehicle_truth_out_ = publishes(channels::kVehicleTruth);
    chla_sample_out_ = publishes(channels::kChlaSample);
    ice_altitude_out_ = publishes(channels::kIceAltitude);
    ridge_detections_out_ = publishes(channels::kRidgeDetections);
    safety_status_out_ = publishes(channels::kSafetyStatus);
    chla_index_out_ = publishes(channels::kChlaIndex);

    // A task at `rate` Hz, its period checked against the clock (the key names it in an error).
    const auto task = [&](const std::string& task_name, const std::string& key, double rate,
                          std::function<void(std::int64_t)> fn) {
      add_task(task_name, rate, floe::runtime::period_for_rate(r, key, rate, run_config().clock), std::move(fn));
    };
    // The step task first: sensors due at the same tick then see the state at t.
    task("step", "rate", config_.rate, [this](std::int64_t t) { step(t); });
    task("chla", "sensors.chla.rate", sensors.chla.rate_hz, [this](std::int64_t t) { sample_chla(t); });
    task("dvl", "sensors.dvl.rate", sensors.dvl.rate_hz, [this](std::int64_t t) { sample_dvl(t); });
    task("ridges", "sensors.ridges.rate", sensors.ridges.rate_hz, [this](std::int64_t t) { detect_ridges(t); });
    task("safety_status", "safety_rate", config_.safety_rate, [this](std::int64_t t) { publish_safety(t); });
  }

  void on_finish(bool) override { publish_safety(now()); }

 private:
  // Integrates the truth to mission time t (idempotent within a tick).
  void advance(std::int64_t t) {
    const double ts = utime_to_seconds(t);
    if (ts <= integrator_->time()) return;
    // The vehicle's own watchdog: without a command for too long, fins centred
    // and the safe propeller setting (vehicle/watchdog.hpp).
    integrator_->set_command(watchdog_->apply(integrator_->time()));
    if (const auto& tr = watchdog_->transition())
      publish_event(tr->engaged ? floe_msgs::mission_event_t::FAULT : floe_msgs::mission_event_t::INFO,
                    tr->engaged ? floe_msgs::mission_event_t::SEV_WARNING : floe_msgs::mission_event_t::SEV_INFO,
                    tr->engaged ? "sim: actuator watchdog engaged: no command since " + std::to_string(tr->since_s) +
                                      " s; fins centred, safe propeller setting"
                                : "sim: actuator watchdog released: commands again");
    integrator_->advance_to(ts);
  }

  floe::core::MotionState truth() const { return integrator_->motion_state(); }

  void step(std::int64_t t) {
    advance(t);
    // Samples asked for again (a restarted or gapped floe-gp): as first sent.
    for (const auto& m : chla_sent_.take_requested()) chla_sample_out_.publish(m);
    const auto& x = integrator_->state();
    const floe::core::MotionState true_state = truth();
    floe_msgs::vehicle_state_t m{};
    m.utime = t;
    m.rudder_rad = x[floe::vehicle::kDeltaR];
    m.stern_rad = x[floe::vehicle::kDeltaS];
    m.rpm = x[floe::vehicle::kRpm];
    floe::runtime::fill_vehicle_state(m, true_state);
    vehicle_truth_out_.publish(m);
    floe::runtime::fill_vehicle_state(m, nav_->measure(true_state, utime_to_seconds(t)));
    vehicle_state_out_.publish(m);

    const Eigen::Vector3d p = true_state.eta.head<3>();
    for (const auto& e : monitor_->check(utime_to_seconds(t), p)) {
      const double pos[3] = {e.position.x(), e.position.y(), e.position.z()};
      const bool collision = e.kind == floe::world::SafetyEventKind::CollisionIce ||
                             e.kind == floe::world::SafetyEventKind::CollisionRidge;
      const std::int8_t severity = e.cleared ? floe_msgs::mission_event_t::SEV_INFO
                                   : collision ? floe_msgs::mission_event_t::SEV_ERROR
                                               : floe_msgs::mission_event_t::SEV_WARNING;
      publish_event(event_kind(e.kind, e.cleared), severity, e.text, e.value, pos, e.ridge);
      if (collision && !e.cleared && config_.stop_on_collision) request_stop(e.text);
    }
  }

  void sample_chla(std::int64_t t) {
    advance(t);
    const auto s = chla_->measure(world_.chla, truth(), utime_to_seconds(t));
    floe_msgs::chla_sample_t m{};
    m.utime = t;
    for (int i = 0; i < 3; ++i) m.position[i] = s.position[i];
    m.value = s.value;
    m = faults_->chla(m, utime_to_seconds(t));
    announce_faults();
    chla_sample_out_.publish(chla_sent_.record(m));
  }

  // A FAULT event for each injected sensor fault that came into force.
  void announce_faults() {
    for (const auto& text : faults_->take_announcements())
      publish_event(floe_msgs::mission_event_t::FAULT, floe_msgs::mission_event_t::SEV_WARNING, "sim: " + text);
  }

  void sample_dvl(std::int64_t t) {
    advance(t);
    const auto d = dvl_->measure(world_.ice, truth(), utime_to_seconds(t));
    floe_msgs::ice_altitude_t m{};
    m.utime = t;
    m.valid = d.valid;
    m.altitude = d.altitude_m;
    m.vehicle_depth = d.vehicle_depth_m;
    m.max_range = config_.sensors.dvl.max_range_m;
    m = faults_->dvl(m, utime_to_seconds(t));
    announce_faults();
    ice_altitude_out_.publish(m);
  }

  void detect_ridges(std::int64_t t) {
    advance(t);
    const auto found = ridges_->detect(world_.ridges, truth(), utime_to_seconds(t));
    floe_msgs::ridge_detections_t m{};
    m.utime = t;
    m.num_ridges = static_cast<std::int32_t>(found.size());
    for (const auto& d : found) {
      m.id.push_back(d.index);
      m.center.push_back({d.ridge.center.x(), d.ridge.center.y(), d.ridge.center.z()});
      m.semi_axes.push_back({d.ridge.semi_axes.x(), d.ridge.semi_axes.y(), d.ridge.semi_axes.z()});
      m.yaw.push_back(d.ridge.yaw);
    }
    ridge_detections_out_.publish(m);
  }

  void publish_safety(std::int64_t t) {
    const auto& s = monitor_->stats();
    floe_msgs::safety_status_t m{};
    m.utime = t;
    m.checks = s.checks;
    const Eigen::Vector3d p = truth().eta.head<3>();
    const double ts = integrator_->time();
    m.clearance = world_.ice_clearance(p, ts);
    m.ridge_value = world_.min_ridge_value(p, ts);
    m.min_clearance = s.min_clearance_m;
    m.min_clearance_utime = floe::runtime::seconds_to_utime(s.t_min_clearance_s);
    for (int i = 0; i < 3; ++i) m.min_clearance_position[i] = s.p_min_clearance[i];
    m.min_ridge_value = s.min_ridge_value;
    m.min_ridge_utime = floe::runtime::seconds_to_utime(s.t_min_ridge_value_s);
    m.min_ridge_index = s.min_ridge_index;
    m.clearance_warnings = s.clearance_warnings;
    m.ice_collisions = s.ice_collisions;
    m.ridge_collisions = s.ridge_collisions;
    m.box_exits = s.box_exits;
    m.time_in_warning_s = s.time_in_warning_s;
    m.time_in_collision_s = s.time_in_collision_s;
    m.time_outside_box_s = s.time_outside_box_s;
    m.min_clearance_required = config_.safety.min_clearance_m;
    safety_status_out_.publish(m);
    floe_msgs::chla_index_t index{};  // so that floe-gp sees a lost last sample
    index.utime = t;
    index.count = static_cast<std::int64_t>(chla_sent_.size());
    chla_index_out_.publish(index);
  }

  floe::vehicle::VehicleConfig vehicle_cfg_;
  floe::runtime::SimConfig config_;
  floe::world::World world_;
  std::unique_ptr<floe::vehicle::Remus100> model_;
  std::unique_ptr<floe::vehicle::VehicleIntegrator> integrator_;
  std::unique_ptr<floe::world::SafetyMonitor> monitor_;
  std::unique_ptr<floe::world::ChlaSensor> chla_;
  std::unique_ptr<floe::world::Dvl> dvl_;
  std::unique_ptr<floe::world::RidgeDetector> ridges_;
  std::unique_ptr<floe::world::NavigationSensor> nav_;
  std::unique_ptr<floe::vehicle::ActuatorWatchdog> watchdog_;
  std::unique_ptr<floe::runtime::SensorFaultInjector> faults_;  // faults.sensor on the chla and dvl messages
  floe::runtime::ChlaArchive chla_sent_;                         // every sample, by seq (sent again on request)
  floe::runtime::Publisher<floe_msgs::vehicle_state_t> vehicle_state_out_;
  floe::runtime::Publisher<floe_msgs::vehicle_state_t> vehicle_truth_out_;
  floe::runtime::Publisher<floe_msgs::chla_sample_t> chla_sample_out_;
  floe::runtime::Publisher<floe_msgs::chla_index_t> chla_index_out_;
  floe::runtime::Publisher<floe_msgs::ice_altitude_t> ice_altitude_out_;
  floe::runtime::Publisher<floe_msgs::ridge_detections_t> ridge_detections_out_;
  floe::runtime::Publisher<floe_msgs::safety_status_t> safety_status_out_;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<SimProcess>(
      argc, argv, "floe-sim",
      "REMUS-100 simulator (CVODE) in the ice world, with sensors and the safety monitor; the lockstep time master.");
}
