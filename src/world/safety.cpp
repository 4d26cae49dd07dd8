#include "floe/world/safety.hpp"

#include <cstdio>
#include <stdexcept>

namespace floe::world {

namespace {

std::string where(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.2f, %.2f, %.2f]", p.x(), p.y(), p.z());
  return buf;
}

std::string number(double v, const char* format = "%.3f") {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

void load_safety_config(core::ConfigReader r, SafetyConfig& cfg) {
  r.optional("min_clearance", cfg.min_clearance_m, core::nonnegative());
  r.optional("report_cleared", cfg.report_cleared);
  r.optional("refine_iterations", cfg.refine_iterations, core::int_in_range(0, 100));
  r.finish();
}

const char* to_string(SafetyEventKind kind) {
  switch (kind) {
    case SafetyEventKind::ClearanceWarning: return "clearance_warning";
    case SafetyEventKind::CollisionIce: return "collision_ice";
    case SafetyEventKind::CollisionRidge: return "collision_ridge";
    case SafetyEventKind::LeftBox: return "left_box";
  }
  return "unknown";
}

SafetyMonitor::SafetyMonitor(const World& world, const SafetyConfig& cfg)
    : world_(&world), cfg_(cfg), in_ridge_(world.ridges.size(), 0) {}

bool SafetyMonitor::in_collision() const {
  if (ice_) return true;
  for (char r : in_ridge_)
    if (r) return true;
  return false;
}

std::vector<SafetyEvent> SafetyMonitor::check(double t_s, const Eigen::Vector3d& p) {
  if (!first_ && !(t_s > t_prev_))
    throw std::invalid_argument("SafetyMonitor::check: time must increase (got " + number(t_s, "%.9g") +
                                " s after " + number(t_prev_, "%.9g") + " s)");
  const World& w = *world_;

  // Sample-and-hold time accounting uses the states of the previous check.
  if (!first_) {
    const double dt = t_s - t_prev_;
    if (warning_) stats_.time_in_warning_s += dt;
    if (in_collision()) stats_.time_in_collision_s += dt;
    if (outside_) stats_.time_outside_box_s += dt;
  }

  const double clearance = w.ice_clearance(p, t_s);
  ++stats_.checks;
  if (clearance < stats_.min_clearance_m) {
    stats_.min_clearance_m = clearance;
    stats_.t_min_clearance_s = t_s;
    stats_.p_min_clearance = p;
  }
  int arg = -1;
  const double ridge_min = w.min_ridge_value(p, t_s, &arg);
  if (ridge_min < stats_.min_ridge_value) {
    stats_.min_ridge_value = ridge_min;
    stats_.t_min_ridge_value_s = t_s;
    stats_.min_ridge_index = arg;
  }

  std::vector<SafetyEvent> events;
  // cond(q, t): the condition; state: its value at the previous check;
  // text(now): the event text (built only when an event is emitted).
  const auto update = [&](auto&& cond, bool& state, SafetyEventKind kind, int ridge, double value, int& counter,
                          auto&& text) {
    const bool now = cond(p, t_s);
    if (first_) {
      state = false;  // the first check opens the episodes that already hold
      if (!now) return;
    } else if (now == state) {
      return;
    }
    state = now;
    if (now) ++counter;
    if (!now && !cfg_.report_cleared) return;
    SafetyEvent e;
    e.t_s = e.t_cross_s = t_s;
    if (!first_ && cfg_.refine_iterations > 0) {
      // cond is !now at s = 0 (previous check) and now at s = 1.
      double lo = 0.0, hi = 1.0;
      for (int i = 0; i < cfg_.refine_iterations; ++i) {
        const double mid = 0.5 * (lo + hi);
        const Eigen::Vector3d q = p_prev_ + mid * (p - p_prev_);
        (cond(q, t_prev_ + mid * (t_s - t_prev_)) == now ? hi : lo) = mid;
      }
      e.t_cross_s = t_prev_ + hi * (t_s - t_prev_);
    }
    e.kind = kind;
    e.cleared = !now;
    e.ridge = ridge;
    e.position = p;
    e.value = value;
    e.text = text(now) + " at " + where(p) + ", t = " + number(t_s, "%.2f") + " s";
    events.push_back(std::move(e));
  };

  update([&](const Eigen::Vector3d& q, double t) { return w.ice_clearance(q, t) < cfg_.min_clearance_m; }, warning_,
         SafetyEventKind::ClearanceWarning, -1, clearance, stats_.clearance_warnings, [&](bool now) {
           return now ? "ice clearance " + number(clearance, "%.2f") + " m < " + number(cfg_.min_clearance_m, "%.2f") + " m"
                      : "ice clearance back to " + number(clearance, "%.2f") + " m";
         });
  update(
      [&](const Eigen::Vector3d& q, double t) {
        return w.ice.draft_at(q.x(), q.y(), t) > 0.0 && w.ice_clearance(q, t) <= 0.0;
      },
      ice_, SafetyEventKind::CollisionIce, -1, clearance, stats_.ice_collisions, [&](bool now) {
        return (now ? "collision with the ice (clearance " : "clear of the ice again (clearance ") +
               number(clearance, "%.2f") + " m)";
      });
  for (std::size_t i = 0; i < w.ridges.size(); ++i) {
    const Ridge& ridge = w.ridges[i];
    const double v = ridge.value(p, t_s);
    bool state = in_ridge_[i] != 0;
    update([&](const Eigen::Vector3d& q, double t) { return ridge.value(q, t) < 1.0; }, state,
           SafetyEventKind::CollisionRidge, static_cast<int>(i), v, stats_.ridge_collisions, [&](bool now) {
             return (now ? "collision with ridge " : "out of ridge ") + std::to_string(i) + " (value " + number(v) + ")";
           });
    in_ridge_[i] = state ? 1 : 0;
  }
  const double out = w.box.distance_outside(p);
  update([&](const Eigen::Vector3d& q, double) { return !w.box.contains(q); }, outside_, SafetyEventKind::LeftBox, -1,
         out, stats_.box_exits, [&](bool now) {
           return now ? "left the mission box (" + number(out, "%.2f") + " m outside)" : std::string("back in the mission box");
         });

  first_ = false;
  t_prev_ = t_s;
  p_prev_ = p;
  return events;
}

}  // namespace floe::world
