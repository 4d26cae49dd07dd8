// Simulated sensors. Each one is a function of the TRUE vehicle state, the
// mission time (passed in; nothing here reads a clock) and, for the noisy
// ones, the sensor's own seeded random stream (floe::core::Rng, so noise is
// reproducible: same seed and same sequence of calls, same readings). The
// simulator process calls them at their rate_hz; the sensors do not schedule.
//
// Frames/units: NED metres, z = depth positive down; angles in radians inside,
// degrees only in config keys named *_deg.
//
// YAML block (load_sensor_config reads the map under `sensors:`):
//   sensors:
//     chla:       {rate: 0.2, noise_std: 0.001, clamp_nonnegative: false}
//     dvl:        {rate: 1.0, max_range: 100, noise_std: 0}
//     ridges:     {rate: 1.0, range: 60, all_known: true}
//     navigation: {rate: 20, position_noise_std: 0, attitude_noise_std_deg: 0,
//                  velocity_noise_std: 0, rate_noise_std_deg: 0}
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "floe/core/config.hpp"
#include "floe/core/random.hpp"
#include "floe/core/vehicle_types.hpp"
#include "floe/world/chla.hpp"
#include "floe/world/ice.hpp"
#include "floe/world/ridge.hpp"

namespace floe::world {

// ---- Chla ------------------------------------------------------------------
// y = Chla(p_true) + sigma_y N(0, 1) (paper Section 4.4: sigma_y = 0.001
// mg/m^3, one sample every 5 s). No clamp at 0 by default: the noise is
// zero-mean as the GP assumes, and the GP itself rejects samples outside its
// accepted range; clamp_nonnegative = true gives max(y, 0) instead.
struct ChlaSensorConfig {
  double rate_hz = 0.2;            // samples per second
  double noise_std = 0.001;        // sigma_y (mg/m^3)
  bool clamp_nonnegative = false;  // y = max(y, 0)
};

struct ChlaSample {
  double t_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // true position of the measurement (m), NED
  double value = 0.0;                                  // measured Chla (mg/m^3), noisy
  double true_value = 0.0;                             // Chla(position) without noise, for logs/metrics
};

class ChlaSensor {
 public:
  ChlaSensor(const ChlaSensorConfig& cfg, std::uint64_t seed) : cfg_(cfg), rng_(seed) {}
  // One normal draw per call (also when noise_std == 0).
  ChlaSample measure(const ChlaField& field, const core::MotionState& state, double t_s);
  const ChlaSensorConfig& config() const { return cfg_; }

 private:
  ChlaSensorConfig cfg_;
  core::Rng rng_;
};

// ---- upward-looking DVL (ice altitude) ---------------------------------------
// a_ice = z - t_ice(x, y, t) (paper Section 4.2: the VERTICAL distance from
// the vehicle to the ice underside), evaluated at the vehicle's true x, y, z.
// The beam is taken as vertical whatever the vehicle's roll and pitch: the
// paper defines the altitude that way and the planners use t_ice = z - a_ice;
// at the paper's |theta| <= 15 deg a tilted beam would read at most 3.5 %
// longer over flat ice. Valid when a_ice <= max_range; beyond, no return
// (valid = false, altitude 0). With the vehicle inside the ice (a_ice < 0, a
// collision the safety monitor reports) the reading is still given, negative,
// so that t_ice = z - a_ice stays right. Noise (noise_std, default 0) is added
// to valid readings only; a draw is consumed per call either way.
struct DvlConfig {
  double rate_hz = 1.0;
  double max_range_m = 100.0;  // (m)
  double noise_std_m = 0.0;    // (m)
};

struct DvlReading {
  double t_s = 0.0;
  bool valid = false;          // false: no return (ice beyond max_range)
  double altitude_m = 0.0;     // a_ice (m), when valid
  double vehicle_depth_m = 0;  // z at the measurement (m): t_ice = vehicle_depth_m - altitude_m
};

class Dvl {
 public:
  Dvl(const DvlConfig& cfg, std::uint64_t seed) : cfg_(cfg), rng_(seed) {}
  DvlReading measure(const IceCanopy& ice, const core::MotionState& state, double t_s);
  const DvlConfig& config() const { return cfg_; }

 private:
  DvlConfig cfg_;
  core::Rng rng_;
};

// ---- ridge detector --------------------------------------------------------
// A ridge is detected when the Euclidean distance from the vehicle's true
// position to the ridge's ellipsoid surface at time t (Ridge::distance: exact,
// 0 inside) is <= range_m. With all_known (the paper: positions and shapes
// fully observable) every ridge is reported at every call whatever the
// distance. Detections are exact (no noise): centre at time t, semi-axes,
// yaw, drift.
struct RidgeDetectorConfig {
  double rate_hz = 1.0;
  double range_m = 60.0;  // (m)
  bool all_known = true;
};

struct RidgeDetection {
  int index = -1;                                       // ridge index in the world (stable)
  Ridge ridge;                                          // centre = centre at t_s, drift = its velocity
  double distance_m = 0.0;                              // vehicle -> surface (m), 0 inside
};

class RidgeDetector {
 public:
  explicit RidgeDetector(const RidgeDetectorConfig& cfg) : cfg_(cfg) {}
  // Sorted by index. The returned Ridge has center = center_at(t_s): its own
  // value(p, 0) is the ridge at t_s, value(p, dt) extrapolates by dt.
  std::vector<RidgeDetection> detect(const std::vector<Ridge>& ridges, const core::MotionState& state,
                                     double t_s) const;
  const RidgeDetectorConfig& config() const { return cfg_; }

 private:
  RidgeDetectorConfig cfg_;
};

// ---- navigation --------------------------------------------------------------
// The navigation solution: the true state plus independent zero-mean
// Gaussian noise per component (default: none, the paper's fully observed
// state). Attitude noise is added to phi, theta, psi and the result wrapped to
// (-pi, pi]. Components whose std is 0 draw nothing.
struct NavigationConfig {
  double rate_hz = 20.0;
  double position_noise_std_m = 0.0;      // x, y, z (m)
  double attitude_noise_std_rad = 0.0;    // phi, theta, psi (rad); YAML attitude_noise_std_deg
  double velocity_noise_std_mps = 0.0;    // u, v, w (m/s)
  double rate_noise_std_radps = 0.0;      // p, q, r (rad/s); YAML rate_noise_std_deg (deg/s)
};

class NavigationSensor {
 public:
  NavigationSensor(const NavigationConfig& cfg, std::uint64_t seed) : cfg_(cfg), rng_(seed) {}
  core::MotionState measure(const core::MotionState& truth, double t_s);
  const NavigationConfig& config() const { return cfg_; }

 private:
  NavigationConfig cfg_;
  core::Rng rng_;
};

// ---- config ------------------------------------------------------------------
struct SensorConfig {
  ChlaSensorConfig chla;
  DvlConfig dvl;
  RidgeDetectorConfig ridges;
  NavigationConfig navigation;
};

// Reads the `sensors` block (r is the reader ON that block; every sub-block
// optional) and calls r.finish(). Rates are in (0, 1000] Hz.
void load_sensor_config(floe::core::ConfigReader r, SensorConfig& cfg);

}  // namespace floe::world
