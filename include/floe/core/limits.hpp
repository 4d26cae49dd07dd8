// The documented limits on what an input file may ask for (README, "Input
// limits and checks"). They keep memory and time bounded on garbage while
// staying far above anything a mission or a planning study needs; every
// refusal names the limit in its one-line message.
//
// Physical ranges are shared by every reader of the same quantity: the
// planning-problem reader (floe plan), the GP model reader (floe gp, the
// `gp` block of a problem file) and the replay reader (floe vehicle replay)
// use these constants, and so does the mission config loader where it checks
// the same quantity.
#pragma once

#include <cstddef>

namespace floe::core::limits {

// ---- files ------------------------------------------------------------------
// YAML / JSON documents (configs, problem files, GP model files).
inline constexpr std::size_t kMaxDocumentBytes = 16u << 20;   // 16 MiB
inline constexpr std::size_t kMaxDocumentNodes = 1000000;     // scalars + maps + sequences, aliases expanded
inline constexpr int kMaxDocumentDepth = 64;                  // nested maps / sequences
// Numeric CSV files (replay commands, GP query points).
inline constexpr std::size_t kMaxCsvBytes = 64u << 20;        // 64 MiB
inline constexpr std::size_t kMaxCsvRows = 1000000;

// ---- geometry (m, NED) ----------------------------------------------------------
// |x|, |y| of any position (state, bounds, ridge centres, GP samples): a
// local frame a quarter of the Earth's circumference wide.
inline constexpr double kMaxHorizontal = 1e7;
// |z| of any depth (z positive down): the deepest ocean is 10.9 km.
inline constexpr double kMaxDepth = 11000.0;
// Ridge semi-axes and GP lengthscales (m): in [kMinLength, kMaxLength]
// (a semi-axis of 1e-300 m overflows the ellipsoid's 1 / a^2).
inline constexpr double kMinLength = 1e-3;
inline constexpr double kMaxLength = 1e7;
// Ridges (ellipsoids) of one planning problem.
inline constexpr std::size_t kMaxRidges = 1000;
// Heading psi (rad): unwrapped headings of up to ~160 turns.
inline constexpr double kMaxHeading = 1000.0;
// Pitch bounds (rad): within (-89, 89) degrees, away from the cos(theta) = 0
// singularity of psi' = r / cos(theta) (the mission's planner.bounds.theta_deg).
inline constexpr double kMaxPitchBound = 89.0 * 3.14159265358979323846 / 180.0;

// ---- motion ------------------------------------------------------------------------
// Surge speed u (m/s): bounds need 0 < u_min <= u_max <= this (the mission
// config requires u > 0 as well).
inline constexpr double kMaxSurge = 20.0;
// Body rates q, r (rad/s), pitch-rate and yaw-rate bounds and inputs.
inline constexpr double kMaxRate = 10.0;

// ---- planning horizons ----------------------------------------------------------------
// Steps of a horizon (the mission's ltp.steps / stp.steps range).
inline constexpr int kMaxHorizonSteps = 1000;
// Step length dt (s) of a horizon or a reference plan.
inline constexpr double kMinStep = 1e-3;
inline constexpr double kMaxStep = 3600.0;
// Rows of an STP reference plan (an LTP horizon).
inline constexpr int kMaxReferenceRows = kMaxHorizonSteps;
// Objective weights.
inline constexpr double kMaxWeight = 1e9;

// ---- Gaussian process -----------------------------------------------------------------
// Samples (rows of X) in a problem or model file: the GP's Cholesky factor
// is n^2 doubles (200 MB at this limit) and costs ~n^3 / 3 flops to build.
inline constexpr std::size_t kMaxGpPoints = 5000;
// |y|, the prior amplitude / value, signal_std and noise_std, in the
// measurement's unit (chlorophyll-a: mg/m^3, where 100 is a bloom): the LTP
// squares the variance (signal_std^4), so 1e9 already overflows Ipopt's scaling.
inline constexpr double kMaxGpValue = 1e4;

// ---- vehicle replay -------------------------------------------------------------------
// Row times t (s) in [0, kMaxReplayTime]: two days of mission time.
inline constexpr double kMaxReplayTime = 172800.0;
// Successive row times at least this far apart (s): CVODE cannot step across
// a gap below its round-off (1e-300 s apart failed inside CVODE).
inline constexpr double kMinReplayStep = 1e-6;
// |rudder|, |stern| commands (deg) and |rpm| accepted before clamping to the
// actuator limits (15 deg, 1525 rpm).
inline constexpr double kMaxFinCommandDeg = 180.0;
inline constexpr double kMaxRpmCommand = 100000.0;

}  // namespace floe::core::limits
