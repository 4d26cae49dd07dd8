#include "floe/control/reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace floe::control {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double turn_sign(TurnDirection d) { return d == TurnDirection::starboard ? 1.0 : -1.0; }

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("scripted reference: " + what); }

}  // namespace

void turn_from_centre(ScriptedReferenceSpec& spec, const Eigen::Vector2d& centre, double depth,
                      double start_bearing_rad) {
  spec.kind = ReferenceKind::turn;
  spec.start = Eigen::Vector3d(centre.x() + spec.radius * std::cos(start_bearing_rad),
                               centre.y() + spec.radius * std::sin(start_bearing_rad), depth);
  // On a circle the track is perpendicular to the radius: +90° when turning
  // clockwise (starboard), −90° counter-clockwise.
  spec.heading = floe::core::wrap_pi(start_bearing_rad + turn_sign(spec.direction) * floe::core::kPi / 2);
}

ScriptedReference::ScriptedReference(const ScriptedReferenceSpec& spec) : spec_(spec) {
  if (!std::isfinite(spec.speed) || spec.speed < 0.0) bad("speed must be finite and >= 0");
  if (!std::isfinite(spec.start_time)) bad("start_time must be finite");
  if (!spec.start.allFinite() || !std::isfinite(spec.heading)) bad("start and heading must be finite");

  switch (spec.kind) {
    case ReferenceKind::line:
      segments_.push_back({spec.start.head<2>(), spec.heading, 0.0, 0.0, kInf});
      break;
    case ReferenceKind::turn:
      if (!(spec.radius > 0.0) || !std::isfinite(spec.radius)) bad("turn radius must be > 0");
      segments_.push_back(
          {spec.start.head<2>(), spec.heading, turn_sign(spec.direction) / spec.radius, 0.0, kInf});
      break;
    case ReferenceKind::dive: {
      if (!(std::abs(spec.pitch) < floe::core::kPi / 2)) bad("dive pitch must be in (-pi/2, pi/2)");
      if (!(spec.depth_min <= spec.depth_max)) bad("depth_min must be <= depth_max");
      if (!(spec.start.z() >= spec.depth_min && spec.start.z() <= spec.depth_max))
        bad("the start depth must lie within [depth_min, depth_max]");
      if (spec.yoyo && (spec.pitch == 0.0 || spec.depth_max == spec.depth_min))
        bad("a yoyo needs a non-zero pitch and depth_max > depth_min");
      segments_.push_back({spec.start.head<2>(), spec.heading, 0.0, 0.0, kInf});
      const double vertical_speed = spec.speed * std::abs(std::sin(spec.pitch));
      const double target = spec.pitch < 0.0 ? spec.depth_max : spec.depth_min;
      dive_level_time_ = vertical_speed > 0.0 ? std::abs(target - spec.start.z()) / vertical_speed : 0.0;
      break;
    }
    case ReferenceKind::lawnmower: {
      if (!(spec.spacing > 0.0) || !std::isfinite(spec.spacing)) bad("lawnmower spacing must be > 0");
      if (!spec.box_min.allFinite() || !spec.box_max.allFinite() || !(spec.box_max.array() > spec.box_min.array()).all())
        bad("lawnmower box_max must exceed box_min in x and y");
      if (spec.legs < 0) bad("lawnmower legs must be >= 0");
      const int a = spec.along == LawnmowerAxis::north ? 0 : 1;  // leg axis
      const int c = 1 - a;                                       // cross axis
      const double r = spec.spacing / 2;
      const double leg = spec.box_max[a] - spec.box_min[a] - 2 * r;
      if (!(leg > 0.0)) bad("lawnmower box is shorter than one spacing along the legs");
      const int fit = static_cast<int>(std::floor((spec.box_max[c] - spec.box_min[c]) / spec.spacing + 1e-9)) + 1;
      const int legs = spec.legs == 0 ? fit : spec.legs;
      if (legs > fit) bad("lawnmower: " + std::to_string(legs) + " legs do not fit in the box (at most " +
                          std::to_string(fit) + ")");
      const double leg_heading = a == 0 ? 0.0 : floe::core::kPi / 2;
      const double cross_heading = c == 0 ? 0.0 : floe::core::kPi / 2;
      // Turning from the leg heading toward the cross direction: starboard
      // when the cross direction lies 90° clockwise of the legs.
      double sign = floe::core::wrap_pi(cross_heading - leg_heading) > 0.0 ? 1.0 : -1.0;
      Eigen::Vector2d p;
      p[a] = spec.box_min[a] + r;
      p[c] = spec.box_min[c];
      double heading = leg_heading, s = 0.0;
      for (int i = 0; i < legs; ++i) {
        segments_.push_back({p, heading, 0.0, s, leg});
        s += leg;
        p += leg * Eigen::Vector2d(std::cos(heading), std::sin(heading));
        if (i + 1 == legs) break;
        const double arc = floe::core::kPi * r;
        segments_.push_back({p, heading, sign / r, s, arc});
        s += arc;
        p += 2 * r * Eigen::Vector2d(std::cos(cross_heading), std::sin(cross_heading));  // exact end of a semicircle
        heading = floe::core::wrap_pi(heading + floe::core::kPi);
        sign = -sign;
      }
      break;
    }
  }
}

double ScriptedReference::path_length() const {
  const Segment& last = segments_.back();
  return last.s0 + last.length;
}

void ScriptedReference::horizontal_at(double s, Eigen::Vector2d& xy, Eigen::Vector2d& tangent) const {
  // The last segment whose start is at or before s.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), s,
                             [](double value, const Segment& seg) { return value < seg.s0; });
  const Segment& seg = it == segments_.begin() ? segments_.front() : *std::prev(it);
  const double ds = std::min(s - seg.s0, seg.length);
  const double psi = seg.heading + seg.curvature * ds;
  tangent = Eigen::Vector2d(std::cos(psi), std::sin(psi));
  if (seg.curvature == 0.0) {
    xy = seg.start + ds * Eigen::Vector2d(std::cos(seg.heading), std::sin(seg.heading));
  } else {
    const double k = seg.curvature;
    xy = seg.start + Eigen::Vector2d((std::sin(psi) - std::sin(seg.heading)) / k,
                                     (std::cos(seg.heading) - std::cos(psi)) / k);
  }
}

namespace {

// The planners' model state [x, y, z, θ, ψ] (m, rad).
using ArcState = Eigen::Matrix<double, 5, 1>;

// One classical RK4 step of length h with u, q, r held (cos θ > 0 for |θ| < π/2).
ArcState arc_step(const ArcState& s0, double u, double q, double r, double h) {
  const auto F = [&](const ArcState& s) {
    ArcState d;
    d << u * std::cos(s[4]) * std::cos(s[3]), u * std::sin(s[4]) * std::cos(s[3]), -u * std::sin(s[3]), q,
        r / std::cos(s[3]);
    return d;
  };
  const ArcState k1 = F(s0), k2 = F(s0 + 0.5 * h * k1), k3 = F(s0 + 0.5 * h * k2), k4 = F(s0 + h * k3);
  return s0 + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace

Reference advance(const Reference& reference, double age_s) {
  Reference out = reference;
  out.horizon.clear();  // the horizon is timed from the reference's own stamp
  out.horizon_dt = 0.0;
  const double dt = reference.horizon_dt;
  // The first step runs to dt; a microsecond of slack keeps a reference that
  // is one step old (t − stamp computed from integer µs stamps) on it.
  const bool past_first_step = reference.horizon.size() > 1 && dt > 0.0 && age_s > dt + 1e-6;
  if (reference.pitch_rate == 0.0 && reference.yaw_rate == 0.0 && !past_first_step) {
    out.position = reference.position + reference.velocity * age_s;
    return out;
  }
  const Eigen::Vector3d& v = reference.velocity;
  double u = v.norm();
  ArcState s;
  s << reference.position, std::atan2(-v.z(), v.head<2>().norm()), std::atan2(v.y(), v.x());
  if (!past_first_step) {
    s = arc_step(s, u, reference.pitch_rate, reference.yaw_rate, age_s);
  } else {
    s = arc_step(s, u, reference.pitch_rate, reference.yaw_rate, dt);
    double done = dt;
    std::size_t k = 1;
    while (done < age_s) {
      const Eigen::Vector3d& input = reference.horizon[k];  // the last input runs to age_s
      const bool last = k + 1 >= reference.horizon.size();
      const double h = last ? age_s - done : std::min(dt, age_s - done);
      u = input[0];
      s = arc_step(s, u, input[1], input[2], h);
      out.pitch_rate = input[1];
      out.yaw_rate = input[2];
      done += h;
      ++k;
    }
  }
  out.position = s.head<3>();
  out.velocity << u * std::cos(s[4]) * std::cos(s[3]), u * std::sin(s[4]) * std::cos(s[3]), -u * std::sin(s[3]);
  return out;
}

Reference ScriptedReference::at(double t_s) const {
  const ScriptedReferenceSpec& sp = spec_;
  const double tau = t_s - sp.start_time;
  const double u = sp.speed;
  const double z0 = sp.kind == ReferenceKind::lawnmower ? sp.depth : sp.start.z();
  Reference ref;
  Eigen::Vector2d xy, tangent;

  if (!(tau >= 0.0)) {  // before the start (or t is NaN): at rest at the start
    horizontal_at(0.0, xy, tangent);
    ref.position << xy, z0;
    return ref;
  }

  if (sp.kind != ReferenceKind::dive) {
    double s = u * tau;
    double speed = u;
    if (s >= path_length()) {  // only a lawnmower ends
      s = path_length();
      speed = 0.0;
    }
    horizontal_at(s, xy, tangent);
    ref.position << xy, z0;
    ref.velocity << speed * tangent, 0.0;
    return ref;
  }

  const double cg = std::cos(sp.pitch);
  const double vertical_speed = u * std::abs(std::sin(sp.pitch));
  double s = 0.0, horizontal_speed = 0.0, z = z0, w = 0.0;
  if (sp.yoyo) {
    // Unfold the bounce: ζ ∈ [0, D) descends from depth_min, ζ ∈ [D, 2D) climbs from depth_max.
    const double d = sp.depth_max - sp.depth_min;
    const double zeta0 = sp.pitch < 0.0 ? z0 - sp.depth_min : d + (sp.depth_max - z0);
    const double zeta = std::fmod(zeta0 + vertical_speed * tau, 2 * d);
    if (zeta < d) {
      z = sp.depth_min + zeta;
      w = vertical_speed;
    } else {
      z = sp.depth_max - (zeta - d);
      w = -vertical_speed;
    }
    horizontal_speed = u * cg;
    s = horizontal_speed * tau;
  } else if (tau < dive_level_time_) {
    w = sp.pitch < 0.0 ? vertical_speed : -vertical_speed;  // z is down: a nose-down path descends
    z = z0 + w * tau;
    horizontal_speed = u * cg;
    s = horizontal_speed * tau;
  } else {
    z = sp.pitch < 0.0 ? sp.depth_max : sp.depth_min;
    if (sp.pitch == 0.0) z = z0;
    horizontal_speed = u;
    s = u * cg * dive_level_time_ + u * (tau - dive_level_time_);
  }
  horizontal_at(s, xy, tangent);
  ref.position << xy, z;
  ref.velocity << horizontal_speed * tangent, w;
  return ref;
}

}  // namespace floe::control
