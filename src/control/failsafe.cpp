#include "floe/control/failsafe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace floe::control {

using floe::core::kPi;
using floe::core::wrap_pi;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCircleSampleSpacing = 5.0;  // m between the checked points of a straight run

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("failsafe: ") + what);
}

bool finite_state(const floe::core::MotionState& s) { return s.eta.allFinite() && s.nu.allFinite(); }

Eigen::Vector2d unit(double heading) { return {std::cos(heading), std::sin(heading)}; }

std::string seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", t);
  return buf;
}

}  // namespace

void validate(const FailsafeSettings& s) {
  check(s.speed > 0.0 && s.speed <= 3.0, "speed must be in (0, 3] m/s");
  check(s.loiter_radius > 0.0 && std::isfinite(s.loiter_radius), "loiter_radius must be > 0 m");
  check(s.ice_clearance >= 0.0 && std::isfinite(s.ice_clearance), "ice_clearance must be >= 0 m");
  check(s.ice_margin >= 0.0 && std::isfinite(s.ice_margin), "ice_margin must be >= 0 m");
  check(s.surface_margin >= 0.0 && std::isfinite(s.surface_margin), "surface_margin must be >= 0 m");
  check(s.floor_margin >= 0.0 && std::isfinite(s.floor_margin), "floor_margin must be >= 0 m");
  check(s.box_margin >= 0.0 && std::isfinite(s.box_margin), "box_margin must be >= 0 m");
  check(s.ridge_margin >= 0.0 && std::isfinite(s.ridge_margin), "ridge_margin must be >= 0 m");
  check(s.vertical_speed > 0.0 && std::isfinite(s.vertical_speed), "vertical_speed must be > 0 m/s");
  check(s.max_heading_error > 0.0 && s.max_heading_error < kPi / 2, "max_heading_error must be in (0, pi/2)");
  check(s.turn_radius > 0.0 && std::isfinite(s.turn_radius), "turn_radius must be > 0 m");
  check(s.convergence_gain > 0.0 && std::isfinite(s.convergence_gain), "convergence_gain must be > 0 1/m");
  check(s.centre_spacing > 0.0 && std::isfinite(s.centre_spacing), "centre_spacing must be > 0 m");
}

// ---- UnderIceFailsafe -------------------------------------------------------

UnderIceFailsafe::UnderIceFailsafe(const FailsafeSettings& settings, const floe::world::MissionBox& box,
                                   std::vector<floe::world::Ridge> ridges)
    : settings_(settings), box_(box) {
  validate(settings);
  check(box.min.allFinite() && box.max.allFinite() && (box.min.array() < box.max.array()).all(),
        "the box needs finite min < max on every axis");
  set_ridges(std::move(ridges));
}

void UnderIceFailsafe::set_ridges(std::vector<floe::world::Ridge> ridges) {
  for (const auto& r : ridges)
    check(r.center.allFinite() && r.drift.allFinite() && std::isfinite(r.yaw) && (r.semi_axes.array() > 0.0).all() &&
              r.semi_axes.allFinite(),
          "a ridge needs a finite centre, drift and yaw and positive semi-axes");
  ridges_ = std::move(ridges);
}

double UnderIceFailsafe::top_depth(std::optional<double> ice_draft_m) const {
  double top = box_.min.z() + settings_.surface_margin;
  if (ice_draft_m) top = std::max(top, *ice_draft_m + settings_.ice_clearance + settings_.ice_margin);
  return top;
}

double UnderIceFailsafe::bottom_depth() const { return box_.max.z() - settings_.floor_margin; }

double UnderIceFailsafe::box_clearance(const Eigen::Vector2d& q) const {
  return std::min({q.x() - box_.min.x(), box_.max.x() - q.x(), q.y() - box_.min.y(), box_.max.y() - q.y()});
}

double UnderIceFailsafe::ridge_clearance(const Eigen::Vector2d& q, double z_lo, double z_hi, double t_s,
                                         double needed) const {
  double c = kInf;
  for (const auto& r : ridges_) {
    // Depths checked: the band's ends, the depth nearest the ridge's centre
    // (its largest horizontal section) and the band's quarter points.
    const double z_star = std::clamp(r.center_at(t_s).z(), z_lo, z_hi);
    const double depths[] = {z_star, z_lo, z_hi, z_lo + 0.25 * (z_hi - z_lo), z_lo + 0.5 * (z_hi - z_lo),
                             z_lo + 0.75 * (z_hi - z_lo)};
    for (const double z : depths) {
      const Eigen::Vector3d p(q.x(), q.y(), z);
      const double v = r.value(p, t_s);
      if (v <= 1.0) return (std::sqrt(v) - 1.0) * r.semi_axes.minCoeff();  // inside: negative
      // On the surface of the ellipsoid scaled by s = √value the distance to
      // the ridge lies in [(s − 1)·min axis, (s − 1)·max axis].
      const double lower = (std::sqrt(v) - 1.0) * r.semi_axes.minCoeff();
      const double upper = (std::sqrt(v) - 1.0) * r.semi_axes.maxCoeff();
      const double d = lower >= needed ? lower : (upper < needed ? upper : r.distance(p, t_s));
      c = std::min(c, d);
    }
  }
  return c;
}

double UnderIceFailsafe::circle_score(const Eigen::Vector2d& centre, double z_lo, double z_hi, double t_s) const {
  // The whole disk: its centre at R + margin from the faces and the ridges.
  const double radius = settings_.loiter_radius;
  const double box = box_clearance(centre) - radius - settings_.box_margin;
  if (ridges_.empty()) return box;
  const double needed = radius + settings_.ridge_margin;
  return std::min(box, ridge_clearance(centre, z_lo, z_hi, t_s, needed) - needed);
}

void UnderIceFailsafe::choose_circle(double t_s, const floe::core::MotionState& state, double z_lo, double z_hi) {
  const double radius = settings_.loiter_radius;
  const Eigen::Vector2d p = state.eta.head<2>();
  const double psi = state.eta(5);
  const Eigen::Vector2d tangent[2] = {p + radius * unit(psi + kPi / 2), p + radius * unit(psi - kPi / 2)};

  // Candidates: the two tangent circles, then the grid over the box.
  std::vector<Eigen::Vector2d> candidates = {tangent[0], tangent[1]};
  const double lo_x = box_.min.x() + radius + settings_.box_margin, hi_x = box_.max.x() - radius - settings_.box_margin;
  const double lo_y = box_.min.y() + radius + settings_.box_margin, hi_y = box_.max.y() - radius - settings_.box_margin;
  if (lo_x <= hi_x && lo_y <= hi_y) {
    const int nx = static_cast<int>(std::floor((hi_x - lo_x) / settings_.centre_spacing)) + 1;
    const int ny = static_cast<int>(std::floor((hi_y - lo_y) / settings_.centre_spacing)) + 1;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        candidates.emplace_back(lo_x + i * settings_.centre_spacing, lo_y + j * settings_.centre_spacing);
  } else {
    candidates.push_back(box_.center().head<2>());
  }

  const double here = ridge_clearance(p, z_lo, z_hi, t_s, settings_.ridge_margin);
  const double keep = std::min(settings_.ridge_margin, here);
  const auto transit_ok = [&](const Eigen::Vector2d& c) {
    const double length = (c - p).norm();
    const int n = static_cast<int>(std::ceil(length / kCircleSampleSpacing));
    for (int i = 1; i <= n; ++i) {
      const Eigen::Vector2d q = p + (c - p) * (static_cast<double>(i) / n);
      if (ridge_clearance(q, z_lo, z_hi, t_s, keep) < keep - 1e-9) return false;
    }
    return true;
  };

  // Ranks: 0 safe, reachable, the vehicle on or outside the circle (it joins
  // from outside, so an overshoot falls inside the clear disk); 1 safe and
  // reachable from inside; 2 safe; 3 not safe (then the largest score).
  double best_cost = kInf, best_score = -kInf;
  int best_rank = 4;
  Eigen::Vector2d best_centre = candidates.front();
  Direction best_direction = Direction::starboard;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Eigen::Vector2d& c = candidates[i];
    const double score = circle_score(c, z_lo, z_hi, t_s);
    const double d0 = (c - tangent[0]).norm(), d1 = (c - tangent[1]).norm();
    const double cost = std::min(d0, d1);
    int rank = 3;
    if (score >= 0.0) {
      const bool outside = i < 2 || (p - c).norm() >= radius;
      const int reachable_rank = outside ? 0 : 1;
      // The straight run is checked only when it could make this the best.
      if (reachable_rank < best_rank || (reachable_rank == best_rank && cost < best_cost))
        rank = transit_ok(c) ? reachable_rank : 2;
      else
        rank = 2;
    }
    const bool better = rank < best_rank || (rank == best_rank && (rank < 3 ? cost < best_cost : score > best_score));
    if (!better) continue;
    best_rank = rank;
    best_cost = cost;
    best_score = score;
    best_centre = c;
    best_direction = d0 <= d1 ? Direction::starboard : Direction::port;
  }
  centre_ = best_centre;
  direction_ = best_direction;
  circle_safe_ = best_rank < 3;
  chosen_at_ = t_s;
}

void UnderIceFailsafe::update_target(std::optional<double> ice_draft_m) {
  if (ice_draft_m) deepest_draft_ = deepest_draft_ ? std::max(*deepest_draft_, *ice_draft_m) : *ice_draft_m;
  ice_known_ = ice_draft_m.has_value();
  const double bottom = bottom_depth();
  double target = bottom;
  if (ice_known_) target = std::clamp(z_engage_, std::min(top_depth(deepest_draft_), bottom), bottom);
  // Only deeper during an episode.
  target_depth_ = std::max(target_depth_, target);
}

void UnderIceFailsafe::engage(double t_s, const floe::core::MotionState& state, std::optional<double> ice_draft_m) {
  if (!std::isfinite(t_s) || !finite_state(state)) throw std::invalid_argument("failsafe: non-finite time or state");
  if (ice_draft_m && !std::isfinite(*ice_draft_m)) ice_draft_m.reset();
  engaged_ = true;
  t_prev_ = t_s;
  z_engage_ = state.eta(2);
  z_ref_ = state.eta(2);
  deepest_draft_.reset();
  target_depth_ = -kInf;
  update_target(ice_draft_m);
  turn_side_ = 0;
  circle_changes_ = 0;
  const double z_lo = std::min(z_ref_, target_depth_) - 1.0, z_hi = std::max(z_ref_, target_depth_) + 1.0;
  choose_circle(t_s, state, z_lo, z_hi);
  heading_cmd_ = state.eta(5);
}

Reference UnderIceFailsafe::update(double t_s, const floe::core::MotionState& state,
                                   std::optional<double> ice_draft_m) {
  if (!std::isfinite(t_s) || !finite_state(state)) throw std::invalid_argument("failsafe: non-finite time or state");
  if (ice_draft_m && !std::isfinite(*ice_draft_m)) ice_draft_m.reset();
  if (!engaged_) engage(t_s, state, ice_draft_m);
  const double dt = std::max(0.0, t_s - t_prev_);
  t_prev_ = t_s;
  update_target(ice_draft_m);

  // Depth: the reference depth ramps toward the target.
  const double step = settings_.vertical_speed * dt;
  const double z_prev = z_ref_;
  z_ref_ = std::clamp(target_depth_, z_ref_ - step, z_ref_ + step);
  const double w = dt > 0.0 ? (z_ref_ - z_prev) / dt : 0.0;

  // The circle, re-chosen when it stops being clear (drifting ridges, a
  // deeper target bringing a ridge section into the band).
  const Eigen::Vector2d p = state.eta.head<2>();
  const double z = state.eta(2);
  const double z_lo = std::min({z, z_ref_, target_depth_}) - 1.0, z_hi = std::max({z, z_ref_, target_depth_}) + 1.0;
  // Without a safe circle (none was found), look again once a second.
  const bool unsafe_now = circle_safe_ && circle_score(centre_, z_lo, z_hi, t_s) < 0.0;
  if (unsafe_now || (!circle_safe_ && t_s - chosen_at_ >= 1.0)) {
    const Eigen::Vector2d before = centre_;
    choose_circle(t_s, state, z_lo, z_hi);
    if (centre_ != before) ++circle_changes_;
  }

  // Course from the circular vector field.
  const double psi = state.eta(5);
  const double lambda = direction_ == Direction::starboard ? 1.0 : -1.0;
  const Eigen::Vector2d r = p - centre_;
  const double d = r.norm();
  double chi = psi;
  if (box_clearance(p) < 0.0) {
    // Outside the box: straight back in, toward the nearest point of the box
    // shrunk by its margin (the vector field's course to a far centre would
    // re-enter at a shallow angle).
    const double m = std::min(settings_.box_margin, 0.5 * (box_.max - box_.min).head<2>().minCoeff());
    const Eigen::Vector2d lo = box_.min.head<2>().array() + m, hi = box_.max.head<2>().array() - m;
    const Eigen::Vector2d entry = p.cwiseMax(lo).cwiseMin(hi);
    chi = std::atan2(entry.y() - p.y(), entry.x() - p.x());
  } else if (d > 1e-6) {
    const double gamma = std::atan2(r.y(), r.x());
    chi = gamma + lambda * (kPi / 2 + std::atan(settings_.convergence_gain * (d - settings_.loiter_radius)));
  }
  const double error = wrap_pi(chi - psi);

  // Large turns: toward the clearer side when the shorter one is not clear.
  if (std::abs(error) < kPi / 4) turn_side_ = 0;
  int side = error >= 0.0 ? 1 : -1;
  if (std::abs(error) > kPi / 2) {
    if (turn_side_ == 0) {
      const auto turn_clearance = [&](int s) {
        const Eigen::Vector2d c = p + settings_.turn_radius * unit(psi + s * kPi / 2);
        double m = kInf;
        for (int i = 0; i < 16; ++i) {
          const Eigen::Vector2d q = c + settings_.turn_radius * unit(2 * kPi * i / 16);
          m = std::min({m, box_clearance(q) - settings_.box_margin,
                        ridge_clearance(q, z_lo, z_hi, t_s, settings_.ridge_margin) - settings_.ridge_margin});
        }
        return m;
      };
      const double shorter = turn_clearance(side), longer = turn_clearance(-side);
      turn_side_ = (shorter >= 0.0 || shorter >= longer) ? side : -side;
    }
    side = turn_side_;
  }
  // The angle to turn going that way, in [0, 2π).
  double magnitude = side > 0 ? error : -error;
  if (magnitude < 0.0) magnitude += 2 * kPi;
  heading_cmd_ = wrap_pi(psi + side * std::min(magnitude, settings_.max_heading_error));

  Reference ref;
  ref.position << p, z_ref_;
  ref.velocity << settings_.speed * unit(heading_cmd_), w;
  return ref;
}

// ---- HandBack -------------------------------------------------------------

HandBack::HandBack(double handback_time_s) : time_(handback_time_s) {
  check(handback_time_s > 0.0 && std::isfinite(handback_time_s), "handback_time must be > 0 s");
}

double HandBack::weight(double t_s) const {
  const double s = std::clamp((t_s - t0_) / time_, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

Reference HandBack::blend(double t_s, const Reference& failsafe, const Reference& planner) const {
  const double w = weight(t_s);
  Reference r;
  r.position = (1.0 - w) * failsafe.position + w * planner.position;
  r.velocity = (1.0 - w) * failsafe.velocity + w * planner.velocity;
  return r;
}

// ---- FailsafeSupervisor ---------------------------------------------------

const char* to_string(FailsafeSupervisor::Mode mode) {
  switch (mode) {
    case FailsafeSupervisor::Mode::waiting: return "waiting";
    case FailsafeSupervisor::Mode::planner: return "planner";
    case FailsafeSupervisor::Mode::failsafe: return "failsafe";
    case FailsafeSupervisor::Mode::handback: return "handback";
  }
  return "unknown";
}

FailsafeSupervisor::FailsafeSupervisor(const FailsafeConfig& config, const floe::world::MissionBox& box,
                                       std::vector<floe::world::Ridge> ridges, double start_s)
    : config_(config),
      failsafe_(config.settings, box, std::move(ridges)),
      handback_(config.handback_time),
      reference_age_("planner reference", config.reference_max_age, start_s, config.startup_grace),
      ice_age_("ice altitude", config.ice_max_age, start_s, 0.0) {}

bool FailsafeSupervisor::planner_reference(double stamp_s, const Reference& reference, std::optional<double> now_s) {
  if (!reference.position.allFinite() || !reference.velocity.allFinite() || !std::isfinite(reference.pitch_rate) ||
      !std::isfinite(reference.yaw_rate) || !(reference.horizon_dt >= 0.0) || !std::isfinite(reference.horizon_dt) ||
      (!reference.horizon.empty() && !(reference.horizon_dt > 0.0)))
    return false;
  for (const Eigen::Vector3d& input : reference.horizon)
    if (!input.allFinite()) return false;
  if (!reference_age_.stamp(stamp_s, now_s)) return false;
  planner_ = reference;
  planner_stamp_ = stamp_s;
  return true;
}

bool FailsafeSupervisor::ice_draft(double stamp_s, double draft_m, std::optional<double> now_s) {
  if (!std::isfinite(draft_m)) return false;
  if (!ice_age_.stamp(stamp_s, now_s)) return false;
  draft_ = draft_m;
  return true;
}

FailsafeSupervisor::Output FailsafeSupervisor::update(double t_s, const floe::core::MotionState& state) {
  if (!std::isfinite(t_s) || !finite_state(state)) throw std::invalid_argument("failsafe: non-finite time or state");
  Output out;
  const auto ref_status = reference_age_.at(t_s);
  out.reference_age_s = ref_status.age_s;
  const std::optional<double> ice = ice_age_.fresh(t_s) ? draft_ : std::nullopt;

  // The planner's reference at t: advanced by its age (advance(): along the
  // planner's arc and its horizon, or p̌ + v̌·age without rates), age bounded
  // by the age limit. A reference that carries the STP's plan stays usable
  // for as long as that plan reaches (follow_horizon): the plan keeps the
  // planners' constraints over its whole horizon, so following it through a
  // few lost references is safe, where extrapolating is not.
  double limit = config_.reference_max_age;
  if (planner_ && config_.follow_horizon) limit = std::max(limit, planner_->horizon_span());
  std::optional<Reference> planner;
  if (ref_status.fresh() || (planner_stamp_ && t_s - *planner_stamp_ <= limit)) {
    const double age = std::clamp(t_s - *planner_stamp_, -limit, limit);  // t − stamp in normal operation
    planner = advance(*planner_, age);
  }
  const double stale_since = planner_stamp_ ? *planner_stamp_ + limit : ref_status.stale_since_s;

  const Mode before = mode_;
  const auto change = [&](Mode to, std::string text) {
    out.events.push_back({t_s, mode_, to, std::move(text)});
    mode_ = to;
  };
  switch (mode_) {
    case Mode::waiting:
      if (planner) change(Mode::planner, "planner reference received");
      else if (ref_status.stale())
        change(Mode::failsafe, "failsafe engaged: no planner reference by " + seconds(ref_status.stale_since_s));
      break;
    case Mode::planner:
      if (!planner)
        change(Mode::failsafe, "failsafe engaged: planner reference stale since " + seconds(stale_since));
      break;
    case Mode::failsafe:
      if (planner) {
        change(Mode::handback, "planner reference back: handing back over " + seconds(handback_.time()));
        handback_.start(t_s);
      }
      break;
    case Mode::handback:
      if (!planner)
        change(Mode::failsafe, "failsafe engaged again: planner reference stale since " +
                                   seconds(stale_since) + " during the hand-back");
      else if (handback_.done(t_s))
        change(Mode::planner, "hand-back complete");
      break;
  }
  if (mode_ == Mode::failsafe && before != Mode::failsafe && before != Mode::handback) {
    ++engagements_;
    failsafe_.disengage();
  }

  if (have_prev_ && (before == Mode::failsafe || before == Mode::handback)) time_in_failsafe_ += t_s - t_prev_;
  have_prev_ = true;
  t_prev_ = t_s;

  out.mode = mode_;
  switch (mode_) {
    case Mode::waiting: break;
    case Mode::planner:
      failsafe_.disengage();
      out.reference = planner;
      break;
    case Mode::failsafe: out.reference = failsafe_.update(t_s, state, ice); break;
    case Mode::handback: out.reference = handback_.blend(t_s, failsafe_.update(t_s, state, ice), *planner); break;
  }
  return out;
}

}  // namespace floe::control
