// Every floe message type round-trips over memq:// with non-trivial content,
// every .lcm file is covered, and every type starts with int64_t utime.
#include <gtest/gtest.h>

#include <floe_msgs/actuator_command_t.hpp>
#include <floe_msgs/chla_index_t.hpp>
#include <floe_msgs/chla_request_t.hpp>
#include <floe_msgs/chla_sample_t.hpp>
#include <floe_msgs/gp_request_t.hpp>
#include <floe_msgs/demo_payload_t.hpp>
#include <floe_msgs/gp_map_t.hpp>
#include <floe_msgs/gp_model_t.hpp>
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/mission_event_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/process_status_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>
#include <floe_msgs/safety_status_t.hpp>
#include <floe_msgs/resend_request_t.hpp>
#include <floe_msgs/resend_t.hpp>
#include <floe_msgs/tick_done_t.hpp>
#include <floe_msgs/tick_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <regex>
#include <set>
#include <vector>

namespace {

double v(int i) { return 0.1 * i - 1.7; }

void fill(floe_msgs::tick_t& m) {
  m.seq = 42; m.final_tick = true; m.realtime_epoch_us = 1700000000000000; m.end_of_run = true;
  m.num_announced = 2; m.announced_publisher = {"sim", "gp"}; m.announced_channel = {"VEHICLE_STATE", "GP_MODEL"};
  m.announced_count = {1, 3};
}
void fill(floe_msgs::tick_done_t& m) {
  m.seq = 42; m.name = "control"; m.next_due_utime = 123456;
  m.num_announced = 1; m.announced_channel = {"ACTUATOR_COMMAND"}; m.announced_count = {1};
}
void fill(floe_msgs::resend_request_t& m) { m.seq = 7; m.requester = "stp"; m.channel = "LTP_PLAN"; }
void fill(floe_msgs::resend_t& m) {
  m.seq = 7; m.publisher = "ltp"; m.channel = "LTP_PLAN"; m.index = 1; m.count = 2; m.size = 3; m.data = {1, 2, 255};
}
void fill(floe_msgs::process_status_t& m) {
  m.name = "sim"; m.pid = 77; m.state = floe_msgs::process_status_t::RUNNING; m.wall_time_s = 1.5; m.ticks = 9;
  m.num_tasks = 2; m.task_name = {"a", "b"}; m.task_rate_hz = {20, 0.5}; m.task_runs = {3, 4};
  m.task_last_duration_s = {1e-4, 2e-4}; m.task_max_duration_s = {3e-4, 4e-4}; m.task_overruns = {0, 1};
  m.num_warnings = 1; m.last_warning = "late"; m.error = "";
}
void fill(floe_msgs::vehicle_state_t& m) {
  for (int i = 0; i < 6; ++i) { m.eta[i] = v(i); m.nu[i] = v(i + 6); }
  m.rudder_rad = 0.1; m.stern_rad = -0.05; m.rpm = 1200;
}
void fill(floe_msgs::actuator_command_t& m) {
  m.rudder_rad = 0.2; m.stern_rad = -0.1; m.rpm = 1100; m.desired_speed = 2; m.desired_pitch = 0.05;
  m.desired_heading = 0.7; m.active = true;
  for (int i = 0; i < 3; ++i) { m.position_error[i] = v(i); m.reference_position[i] = v(i + 3); m.reference_velocity[i] = v(i + 6); }
}
void fill(floe_msgs::chla_index_t& m) { m.count = 42; }
void fill(floe_msgs::chla_request_t& m) { m.requester = "gp"; m.from_seq = 3; m.to_seq = 9; }
void fill(floe_msgs::gp_request_t& m) { m.requester = "ltp"; m.have_version = 41; }
void fill(floe_msgs::chla_sample_t& m) { m.seq = 5; for (int i = 0; i < 3; ++i) m.position[i] = v(i); m.value = 0.87; }
void fill(floe_msgs::ice_altitude_t& m) { m.valid = true; m.altitude = 8.5; m.vehicle_depth = 11; m.max_range = 100; }
void fill(floe_msgs::ridge_detections_t& m) {
  m.num_ridges = 2; m.id = {0, 1};
  m.center = {{100, 100, 0}, {150, 200, 0}}; m.semi_axes = {{75, 7.5, 15}, {75, 7.5, 15}}; m.yaw = {0, 0.3};
}
void fill(floe_msgs::planner_reference_t& m) {
  for (int i = 0; i < 3; ++i) { m.position[i] = v(i); m.velocity[i] = v(i + 3); m.input[i] = v(i + 6); }
  for (int i = 0; i < 5; ++i) m.state[i] = v(i + 9);
  m.source = floe_msgs::planner_reference_t::SAFE_FALLBACK; m.lead_distance = 3.5;
  m.horizon_dt = 0.2; m.horizon_steps = 2; m.horizon_input = {{2, 0.01, -0.02}, {1.9, 0, 0.03}};
}
void fill(floe_msgs::plan_t& m) {
  m.valid_from_utime = 2200000; m.seq = 3; m.planner = "ltp"; m.status = floe_msgs::plan_t::SOLVED;
  m.in_force_is_new = true; m.iterations = 17; m.solve_time_s = 0.004; m.objective = -12.3;
  m.max_constraint_violation = 1e-9; m.winning_start = 2; m.num_starts = 8; m.gp_samples = 40; m.gp_version = 41; m.gp_checksum = 1234;
  m.dt = 2; for (int i = 0; i < 5; ++i) m.initial_state[i] = v(i);
  m.num_steps = 3; m.inputs.assign(3, std::vector<double>{2, 0.01, -0.02});
  m.states.assign(3, std::vector<double>{1, 2, 3, 0.1, 0.2}); m.message = "";
}
void fill(floe_msgs::gp_model_t& m) {
  m.version = 12; m.base_version = 11; m.kind = floe_msgs::gp_model_t::DELTA; m.signal_std = 0.175;
  m.lengthscales[0] = m.lengthscales[1] = 125; m.lengthscales[2] = 6.3; m.noise_std = 0.001; m.jitter = 1e-6;
  m.prior_kind = 1; m.prior_value = 0; m.prior_amplitude = 1; m.prior_center[0] = 150; m.prior_center[1] = 150;
  m.prior_center[2] = 10; m.prior_lengthscales[0] = 125; m.prior_lengthscales[1] = 125; m.prior_lengthscales[2] = 6.3;
  m.num_removed = 1; m.removed_ids = {4}; m.num_samples = 2; m.sample_ids = {10, 11};
  m.positions = {{1, 2, 3}, {4, 5, 6}}; m.values = {0.5, 0.6}; m.counts = {1, 2}; m.total_samples = 9; m.checksum = -77;
}
void fill(floe_msgs::gp_map_t& m) {
  m.version = 3; m.origin[0] = 0; m.spacing[0] = m.spacing[1] = m.spacing[2] = 10; m.nx = 2; m.ny = 2; m.nz = 1;
  m.num_points = 4; m.mean = {0.1f, 0.2f, 0.3f, 0.4f}; m.variance = {0.01f, 0.02f, 0.03f, 0.04f};
}
void fill(floe_msgs::mission_event_t& m) {
  m.seq = 1; m.source = "sim"; m.kind = floe_msgs::mission_event_t::COLLISION_RIDGE;
  m.severity = floe_msgs::mission_event_t::SEV_ERROR; m.ridge = 1; for (int i = 0; i < 3; ++i) m.position[i] = v(i);
  m.value = 0.8; m.text = "inside ridge 1";
}
void fill(floe_msgs::safety_status_t& m) {
  m.checks = 100; m.clearance = 7.5; m.ridge_value = 3.2; m.min_clearance = 5.1; m.min_clearance_utime = 50000;
  for (int i = 0; i < 3; ++i) m.min_clearance_position[i] = v(i);
  m.min_ridge_value = 1.4; m.min_ridge_utime = 70000; m.min_ridge_index = 1; m.clearance_warnings = 2;
  m.ice_collisions = 0; m.ridge_collisions = 1; m.box_exits = 0; m.time_in_warning_s = 1.5;
  m.time_in_collision_s = 0.25; m.time_outside_box_s = 0; m.min_clearance_required = 5;
}
void fill(floe_msgs::demo_payload_t& m) { m.source = "a"; m.task = "t"; m.count = 4; m.value = 0.25; }

template <class Msg>
std::vector<std::uint8_t> encoded(const Msg& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

template <class Msg>
struct Receiver {
  std::vector<Msg> got;
  void on(const lcm::ReceiveBuffer*, const std::string&, const Msg* m) { got.push_back(*m); }
};

std::set<std::string>& tested() {
  static std::set<std::string> names;
  return names;
}

template <class Msg>
void round_trip() {
  lcm::LCM bus("memq://");
  ASSERT_TRUE(bus.good());
  Msg m{};
  m.utime = 1234567;
  fill(m);
  Receiver<Msg> rx;
  bus.subscribe("CH", &Receiver<Msg>::on, &rx);
  bus.publish("CH", &m);
  while (bus.handleTimeout(0) > 0) {
  }
  ASSERT_EQ(rx.got.size(), 1u) << Msg::getTypeName();
  EXPECT_EQ(rx.got[0].utime, 1234567);
  EXPECT_EQ(encoded(rx.got[0]), encoded(m)) << Msg::getTypeName();
  tested().insert(Msg::getTypeName());
}

}  // namespace

TEST(Messages, EveryTypeRoundTripsOverMemq) {
  round_trip<floe_msgs::tick_t>();
  round_trip<floe_msgs::tick_done_t>();
  round_trip<floe_msgs::resend_request_t>();
  round_trip<floe_msgs::resend_t>();
  round_trip<floe_msgs::process_status_t>();
  round_trip<floe_msgs::vehicle_state_t>();
  round_trip<floe_msgs::actuator_command_t>();
  round_trip<floe_msgs::chla_sample_t>();
  round_trip<floe_msgs::chla_request_t>();
  round_trip<floe_msgs::chla_index_t>();
  round_trip<floe_msgs::gp_request_t>();
  round_trip<floe_msgs::ice_altitude_t>();
  round_trip<floe_msgs::ridge_detections_t>();
  round_trip<floe_msgs::planner_reference_t>();
  round_trip<floe_msgs::plan_t>();
  round_trip<floe_msgs::gp_model_t>();
  round_trip<floe_msgs::gp_map_t>();
  round_trip<floe_msgs::mission_event_t>();
  round_trip<floe_msgs::safety_status_t>();
  round_trip<floe_msgs::demo_payload_t>();

  // Every .lcm file of the repo is covered, and each starts with utime.
  std::set<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(FLOE_SOURCE_DIR) + "/lcmtypes")) {
    if (e.path().extension() != ".lcm") continue;
    files.insert(e.path().stem().string());
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::smatch first_field;
    ASSERT_TRUE(std::regex_search(text, first_field, std::regex(R"(\{\s*(?://[^\n]*\n\s*)*([a-z0-9_]+)\s+([a-z_]+))")))
        << e.path();
    EXPECT_EQ(first_field[1].str() + " " + first_field[2].str(), "int64_t utime") << e.path();
  }
  EXPECT_EQ(files, tested());
}
