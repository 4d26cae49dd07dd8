#include "floe/world/campaign.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <limits>

#include "floe/core/angles.hpp"

namespace floe::world {

namespace {

using core::ConfigError;
using core::ConfigReader;

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

[[noreturn]] void fail_at(const std::string& file, const std::string& path, const std::string& expected,
                          const YAML::Node& got) {
  throw ConfigError(file + ": " + path + ": expected " + expected + ", got " + core::describe_node(got));
}

const char* kDistExpected =
    "a number, {uniform: [lo, hi]}, {integer: [lo, hi]} or {choice: [a, b, ...]}";

Distribution parse_distribution(const YAML::Node& node, const std::string& file, const std::string& path) {
  double v = 0.0;
  if (node.IsScalar() && core::convert_node(node, v)) {
    if (!std::isfinite(v)) fail_at(file, path, "a finite number", node);
    return Distribution::fixed(v);
  }
  if (!node.IsMap() || node.size() != 1) fail_at(file, path, kDistExpected, node);
  const std::string kind = node.begin()->first.as<std::string>();
  const YAML::Node arg = node.begin()->second;
  const std::string sub = path + "." + kind;
  Distribution d;
  if (kind == "uniform" || kind == "integer") {
    std::array<double, 2> r{};
    if (!core::convert_node(arg, r) || !(r[0] <= r[1]))
      fail_at(file, sub, "[lo, hi] with finite lo <= hi", arg);
    if (kind == "integer" && (r[0] != std::floor(r[0]) || r[1] != std::floor(r[1])))
      fail_at(file, sub, "[lo, hi] of whole numbers", arg);
    d.kind = kind == "uniform" ? Distribution::Kind::Uniform : Distribution::Kind::Integer;
    d.lo = r[0];
    d.hi = r[1];
    return d;
  }
  if (kind == "choice") {
    std::vector<double> values;
    if (!core::convert_node(arg, values) || values.empty())
      fail_at(file, sub, "a non-empty sequence of numbers", arg);
    d.kind = Distribution::Kind::Choice;
    d.values = values;
    d.lo = *std::min_element(values.begin(), values.end());
    d.hi = *std::max_element(values.begin(), values.end());
    return d;
  }
  fail_at(file, path, kDistExpected, node);
}

// Optional distribution under `key` of r.
std::optional<Distribution> optional_distribution(ConfigReader& r, const std::string& key) {
  if (!r.has(key)) {
    r.optional_section(key);  // marks it read
    return std::nullopt;
  }
  return parse_distribution(r.raw(key), r.file(), r.path_of(key));
}

Distribution distribution_or(ConfigReader& r, const std::string& key, const Distribution& fallback) {
  auto d = optional_distribution(r, key);
  return d ? *d : fallback;
}

std::optional<Distribution3> optional_distribution3(ConfigReader& r, const std::string& key) {
  if (!r.has(key)) {
    r.optional_section(key);
    return std::nullopt;
  }
  const YAML::Node node = r.raw(key);
  if (!node.IsSequence() || node.size() != 3)
    fail_at(r.file(), r.path_of(key), "a sequence of 3 distributions", node);
  Distribution3 out;
  for (std::size_t i = 0; i < 3; ++i)
    out[i] = parse_distribution(node[i], r.file(), r.path_of(key) + "[" + std::to_string(i) + "]");
  return out;
}

Distribution3 distribution3_or(ConfigReader& r, const std::string& key, const Distribution3& fallback) {
  auto d = optional_distribution3(r, key);
  return d ? *d : fallback;
}

void require_count(const ConfigReader& r, const std::string& key, const Distribution& d, int lo, int hi) {
  bool whole = d.kind == Distribution::Kind::Integer;
  if (d.kind == Distribution::Kind::Fixed || d.kind == Distribution::Kind::Choice) {
    whole = true;
    for (double v : d.values) whole = whole && v == std::floor(v);
  }
  if (!whole || d.min() < lo || d.max() > hi)
    throw ConfigError(r.file() + ": " + r.path_of(key) + ": expected a whole number or an integer/choice distribution within [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "], got " + core::describe_node(r.raw(key)));
}

void require_min(const ConfigReader& r, const std::string& key, const Distribution& d, double lo, bool strict,
                 const std::string& what) {
  if (strict ? d.min() > lo : d.min() >= lo) return;
  throw ConfigError(r.file() + ": " + r.path_of(key) + ": expected " + what + ", got " +
                    core::describe_node(r.raw(key)));
}

Eigen::Vector3d draw3(const Distribution3& d, core::Rng& rng) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = d[static_cast<std::size_t>(i)].draw(rng);
  return v;
}

double yaml_double(const YAML::Node& root, std::initializer_list<const char*> path, double fallback,
                   const std::string& file) {
  YAML::Node n = YAML::Clone(root);
  std::string dotted;
  for (const char* key : path) {
    dotted += (dotted.empty() ? "" : ".") + std::string(key);
    if (!n.IsMap() || !n[key]) return fallback;
    n.reset(n[key]);
  }
  double v = 0.0;
  if (!core::convert_node(n, v)) fail_at(file, dotted, "a number", n);
  return v;
}

}  // namespace

std::string shortest_decimal(double v) {
  char buf[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {  // whole numbers without an exponent
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

namespace {

YAML::Node num_node(double v) { return YAML::Node(shortest_decimal(v)); }

}  // namespace

// ---- Distribution -----------------------------------------------------------

double Distribution::draw(core::Rng& rng) const {
  const double u = rng.uniform();
  switch (kind) {
    case Kind::Fixed:
      return values.front();
    case Kind::Uniform: {
      char buf[32];  // 6 significant digits: readable configs, the value flown is the value written
      std::snprintf(buf, sizeof buf, "%.6g", lo + (hi - lo) * u);
      return std::clamp(std::strtod(buf, nullptr), lo, hi);
    }
    case Kind::Integer:
      return std::min(hi, lo + std::floor(u * (hi - lo + 1.0)));
    case Kind::Choice:
      return values[std::min(values.size() - 1, static_cast<std::size_t>(u * static_cast<double>(values.size())))];
  }
  return values.front();
}

double Distribution::min() const { return kind == Kind::Fixed ? values.front() : lo; }
double Distribution::max() const { return kind == Kind::Fixed ? values.front() : hi; }

// ---- spec -------------------------------------------------------------------

CampaignSpec parse_campaign_spec(const std::string& yaml_text, const std::string& name) {
  const core::ConfigDocument doc = core::ConfigDocument::from_string(yaml_text, name);
  ConfigReader r = doc.reader();
  CampaignSpec s;
  s.file = name;

  std::string base;
  r.required("base", base, core::non_empty());
  std::filesystem::path bp(base);
  if (bp.is_relative()) bp = std::filesystem::path(name).parent_path() / bp;
  s.base_config = bp.lexically_normal().string();
  r.optional("runs", s.runs, core::int_in_range(1, 1000000));
  std::int64_t seed = static_cast<std::int64_t>(s.seed);
  r.optional("seed", seed, core::int64_at_least(0));
  s.seed = static_cast<std::uint64_t>(seed);

  {
    ConfigReader m = r.optional_section("mission");
    if (m.has("end_time")) {
      double t = 0;
      m.required("end_time", t, core::in_range(0.0, 1e7));
      s.end_time_s = t;
    }
    std::vector<std::string> planners = s.planners;
    m.optional("planners", planners,
               core::Check<std::vector<std::string>>{
                   "a non-empty list of distinct planners from adaptive, lawnmower", [](const auto& v) {
                     if (v.empty() || v.size() > 2) return false;
                     for (const auto& p : v)
                       if (p != "adaptive" && p != "lawnmower") return false;
                     return v.size() == 1 || v[0] != v[1];
                   }});
    s.planners = planners;
    m.finish();
  }
  {
    ConfigReader ice = r.optional_section("ice");
    const std::pair<const char*, std::optional<Distribution>*> keys[] = {{"h0", &s.h0}, {"r0", &s.r0}, {"rr", &s.rr}};
    for (const auto& [key, d] : keys) {
      *d = optional_distribution(ice, key);
      if (*d) require_min(ice, key, **d, 0.0, false, "a distribution of numbers >= 0");
    }
    ice.finish();
  }
  if (r.has("ridges")) {
    ConfigReader rr = r.section("ridges");
    RidgeDistribution d;
    d.count = distribution_or(rr, "count", d.count);
    if (rr.has("count")) require_count(rr, "count", d.count, 0, 4);
    d.center = distribution3_or(rr, "center", d.center);
    d.yaw_deg = distribution_or(rr, "yaw_deg", d.yaw_deg);
    d.semi_axes = distribution3_or(rr, "semi_axes", d.semi_axes);
    for (const auto& a : d.semi_axes) require_min(rr, "semi_axes", a, 0.0, true, "3 distributions of numbers > 0");
    rr.finish();
    s.ridges = d;
  } else {
    r.optional_section("ridges");
  }
  if (r.has("chla")) {
    ConfigReader c = r.section("chla");
    ChlaDistribution d;
    d.count = distribution_or(c, "count", d.count);
    if (c.has("count")) require_count(c, "count", d.count, 1, 5);
    d.center = distribution3_or(c, "center", d.center);
    d.lengthscales = distribution3_or(c, "lengthscales", d.lengthscales);
    for (const auto& a : d.lengthscales)
      require_min(c, "lengthscales", a, 0.0, true, "3 distributions of numbers > 0");
    d.amplitude = distribution_or(c, "amplitude", d.amplitude);
    c.finish();
    s.chla = d;
  } else {
    r.optional_section("chla");
  }
  {
    ConfigReader st = r.optional_section("start");
    s.start_position = optional_distribution3(st, "position");
    s.start_heading_deg = optional_distribution(st, "heading_deg");
    st.finish();
  }
  {
    ConfigReader se = r.optional_section("sensors");
    const std::pair<const char*, const char*> keys[] = {
        {"chla_noise_std", "sim.sensors.chla.noise_std"},
        {"dvl_noise_std", "sim.sensors.dvl.noise_std"},
        {"position_noise_std", "sim.sensors.navigation.position_noise_std"},
        {"attitude_noise_std_deg", "sim.sensors.navigation.attitude_noise_std_deg"}};
    for (const auto& [key, target] : keys) {
      auto d = optional_distribution(se, key);
      if (!d) continue;
      require_min(se, key, *d, 0.0, false, "a distribution of numbers >= 0");
      s.sensors[target] = *d;
    }
    se.finish();
  }
  {
    ConfigReader nm = r.optional_section("near_miss");
    nm.optional("ridge_value", s.near_miss_ridge_value, core::at_least(1.0));
    nm.optional("clearance_m", s.near_miss_clearance_m, core::nonnegative());
    nm.finish();
  }
  {
    ConfigReader ru = r.optional_section("rules");
    ru.optional("max_attempts", s.max_attempts, core::int_in_range(1, 100000));
    ru.optional("grid_spacing", s.grid_spacing_m, core::in_range(0.5, 100.0));
    ru.optional("min_reachable_fraction", s.min_reachable_fraction, core::in_range(0.0, 1.0));
    ru.finish();
  }
  {
    ConfigReader en = r.optional_section("engine");
    en.optional("timeout_s", s.timeout_s, core::in_range(1.0, 1e6));
    en.optional("retries", s.retries, core::int_in_range(0, 100));
    en.finish();
  }
  r.finish();
  return s;
}

CampaignSpec load_campaign_spec(const std::string& path) {
  const core::ConfigDocument doc = core::ConfigDocument::load_file(path);  // "cannot read" / syntax errors
  return parse_campaign_spec(YAML::Dump(doc.root()), path);
}

CampaignBase load_campaign_base(const std::string& path, const std::vector<std::string>& sets) {
  CampaignBase b;
  b.doc = core::ConfigDocument::load_file(path);
  for (const auto& s : sets) b.doc.apply_override(s);
  load_world_config(b.doc.optional_section("world"), b.world);
  const YAML::Node root = b.doc.root();
  const std::string& f = b.doc.file();
  const YAML::Node pos = root["vehicle"] && root["vehicle"]["initial"] ? root["vehicle"]["initial"]["position"] : YAML::Node();
  if (pos && !core::convert_node(pos, b.start_position))
    fail_at(f, "vehicle.initial.position", "a sequence of 3 numbers", pos);
  const YAML::Node att = root["vehicle"] && root["vehicle"]["initial"] ? root["vehicle"]["initial"]["attitude_deg"] : YAML::Node();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  if (att && !core::convert_node(att, a)) fail_at(f, "vehicle.initial.attitude_deg", "a sequence of 3 numbers", att);
  b.start_heading_deg = a.z();
  b.ridge_margin_m = yaml_double(root, {"planner", "ridge_margin"}, 12.0, f);
  b.min_clearance_m = yaml_double(root, {"planner", "min_clearance"}, 5.0, f) +
                      yaml_double(root, {"planner", "clearance_margin"}, 1.0, f);
  const char* axes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const YAML::Node n = root["planner"] && root["planner"]["bounds"] ? root["planner"]["bounds"][axes[i]] : YAML::Node();
    std::array<double, 2> r{b.planner_bounds.min[i], b.planner_bounds.max[i]};
    if (n && (!core::convert_node(n, r) || !(r[0] <= r[1])))
      fail_at(f, std::string("planner.bounds.") + axes[i], "[lo, hi] with lo <= hi", n);
    b.planner_bounds.min[i] = r[0];
    b.planner_bounds.max[i] = r[1];
  }
  // planner.box_margin (runtime/planner_link.hpp): the planners' position
  // bounds end that far inside the mission box; auto is
  // automatic_box_margin(stp.max_lead, planner.bounds.u's top, 1 / stp.rate, planner.ridge_margin).
  const YAML::Node bm = root["planner"] ? root["planner"]["box_margin"] : YAML::Node();
  if (bm && !(bm.IsScalar() && bm.Scalar() == "auto")) {
    double m = 0.0;
    if (!core::convert_node(bm, m) || !(m >= 0.0)) fail_at(f, "planner.box_margin", "auto or a margin in metres >= 0", bm);
    b.box_margin = BoxMargin{m, m};
  } else {
    const YAML::Node u = root["planner"] && root["planner"]["bounds"] ? root["planner"]["bounds"]["u"] : YAML::Node();
    std::array<double, 2> ur{2.0, 2.0};
    if (u && !core::convert_node(u, ur)) fail_at(f, "planner.bounds.u", "[lo, hi]", u);
    b.box_margin = automatic_box_margin(yaml_double(root, {"stp", "max_lead"}, 4.0, f), ur[1],
                                        1.0 / yaml_double(root, {"stp", "rate"}, 5.0, f), b.ridge_margin_m);
  }
  {
    const YAML::Node u = root["planner"] && root["planner"]["bounds"] ? root["planner"]["bounds"]["u"] : YAML::Node();
    const YAML::Node r = root["planner"] && root["planner"]["bounds"] ? root["planner"]["bounds"]["r_deg"] : YAML::Node();
    std::array<double, 2> ur{2.0, 2.0}, rr{-8.6, 8.6};
    if (u && !core::convert_node(u, ur)) fail_at(f, "planner.bounds.u", "[lo, hi]", u);
    if (r && !core::convert_node(r, rr)) fail_at(f, "planner.bounds.r_deg", "[lo, hi]", r);
    const double r_max = core::deg_to_rad(std::min(std::fabs(rr[0]), std::fabs(rr[1])));
    b.turn_radius_m = r_max > 0 ? ur[1] / r_max : std::numeric_limits<double>::infinity();
  }
  const MissionBox inner = b.world.box.inset(b.box_margin.horizontal, b.box_margin.vertical);
  b.planner_bounds.min = b.planner_bounds.min.cwiseMax(inner.min);
  b.planner_bounds.max = b.planner_bounds.max.cwiseMin(inner.max);
  return b;
}

// ---- rules ------------------------------------------------------------------

namespace {

// The start_cannot_turn rule: a constant-rate turn of radius turn_radius_m to
// one side from the start, sampled every metre of arc, until the heading
// points at the box centre (or after 180 deg); true when one side stays
// inside the planner bounds and outside the inflated ridges.
bool turn_is_possible(const CampaignBase& base, const World& world, const std::vector<Ridge>& inflated,
                      const Eigen::Vector3d& start, double heading) {
  const Eigen::Vector3d centre = world.box.center();
  const double radius = base.turn_radius_m;
  auto free = [&](const Eigen::Vector3d& p) {
    if (!base.planner_bounds.contains(p)) return false;
    for (const auto& r : inflated)
      if (r.value(p, 0.0) < 1.0) return false;
    return true;
  };
  for (const double side : {1.0, -1.0}) {
    double psi = heading;
    Eigen::Vector3d p = start;
    const double step = std::isfinite(radius) && radius > 0 ? 1.0 / radius : 0.0;  // rad per metre
    bool ok = true;
    for (double turned = 0.0; turned <= M_PI; turned += step) {
      const double to_centre = std::atan2(centre.y() - p.y(), centre.x() - p.x());
      if (std::fabs(std::remainder(to_centre - psi, 2.0 * M_PI)) <= step || step == 0.0) break;
      if (!free(p)) {
        ok = false;
        break;
      }
      // One metre of arc.
      const Eigen::Vector3d c = start + side * radius * Eigen::Vector3d(-std::sin(heading), std::cos(heading), 0.0);
      psi += side * step;
      p = c - side * radius * Eigen::Vector3d(-std::sin(psi), std::cos(psi), 0.0);
      p.z() = start.z();
    }
    if (ok && free(p)) return true;
  }
  return false;
}

}  // namespace

Rejection check_world(const CampaignSpec& spec, const CampaignBase& base, const World& world,
                      const Eigen::Vector3d& start, double start_heading_deg, double* reachable_fraction) {
  const double heading_rad = core::deg_to_rad(start_heading_deg);
  Rejection out;
  if (!world.box.contains(start) || !base.planner_bounds.contains(start)) {
    out.rule = "start_outside_box";
    out.detail = "start [" + fmt(start.x()) + ", " + fmt(start.y()) + ", " + fmt(start.z()) + "] m outside the " +
                 (world.box.contains(start) ? "planner bounds" : "mission box");
    return out;
  }
  std::vector<Ridge> inflated = world.ridges;
  for (auto& r : inflated) r.semi_axes.array() += base.ridge_margin_m;
  for (std::size_t i = 0; i < inflated.size(); ++i) {
    const double v = inflated[i].value(start, 0.0);
    if (v < 1.0) {
      out.rule = "start_in_ridge_margin";
      out.detail = "ridge " + std::to_string(i + 1) + " inflated by " + fmt(base.ridge_margin_m) + " m: value " + fmt(v) + " < 1";
      return out;
    }
  }
  const double clearance = world.ice_clearance(start, 0.0);
  if (clearance < base.min_clearance_m) {
    out.rule = "start_above_clearance";
    out.detail = "start " + fmt(clearance) + " m below the ice, needs " + fmt(base.min_clearance_m);
    return out;
  }

  if (!turn_is_possible(base, world, inflated, start, heading_rad)) {
    out.rule = "start_cannot_turn";
    out.detail = "heading " + fmt(core::rad_to_deg(heading_rad)) + " deg at [" + fmt(start.x()) + ", " + fmt(start.y()) +
                 "]: both turns of radius " + fmt(base.turn_radius_m) +
                 " m toward the box centre leave the planner bounds or enter a ridge margin";
    return out;
  }

  // no_safe_path: flood fill over free cells from the start's cell.
  const double g = spec.grid_spacing_m;
  const double zlo = std::max(world.box.min.z(), base.planner_bounds.min.z());
  const double zhi = std::min(world.box.max.z(), base.planner_bounds.max.z());
  const int nx = static_cast<int>(std::floor(world.box.size().x() / g)) + 1;
  const int ny = static_cast<int>(std::floor(world.box.size().y() / g)) + 1;
  const int nz = zhi >= zlo ? static_cast<int>(std::floor(zhi - zlo)) + 1 : 0;
  auto at = [&](int i, int j, int k) {
    return Eigen::Vector3d(world.box.min.x() + i * g, world.box.min.y() + j * g, zlo + k);
  };
  std::vector<char> free(static_cast<std::size_t>(nx) * ny * std::max(nz, 0), 0);
  auto idx = [&](int i, int j, int k) { return (static_cast<std::size_t>(k) * ny + j) * nx + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector3d top = at(i, j, 0);
      const double floor_z = world.ice.draft(top.x(), top.y()) + base.min_clearance_m;
      for (int k = 0; k < nz; ++k) {
        const Eigen::Vector3d p = at(i, j, k);
        if (p.z() < floor_z || !base.planner_bounds.contains(p)) continue;
        bool ok = true;
        for (const auto& r : inflated) ok = ok && r.value(p, 0.0) >= 1.0;
        free[idx(i, j, k)] = ok;
      }
    }
  // Start cell: the free cell nearest to the start among the 8 grid corners around it.
  int si = -1, sj = -1, sk = -1;
  double best = std::numeric_limits<double>::infinity();
  const int i0 = static_cast<int>(std::floor((start.x() - world.box.min.x()) / g));
  const int j0 = static_cast<int>(std::floor((start.y() - world.box.min.y()) / g));
  const int k0 = static_cast<int>(std::floor(start.z() - zlo));
  for (int di = 0; di <= 1; ++di)
    for (int dj = 0; dj <= 1; ++dj)
      for (int dk = 0; dk <= 1; ++dk) {
        const int i = i0 + di, j = j0 + dj, k = k0 + dk;
        if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz || !free[idx(i, j, k)]) continue;
        const double d = (at(i, j, k) - start).norm();
        if (d < best) best = d, si = i, sj = j, sk = k;
      }
  double fraction = 0.0;
  if (si >= 0) {
    std::vector<char> seen(free.size(), 0), column(static_cast<std::size_t>(nx) * ny, 0);
    std::deque<std::array<int, 3>> queue{{si, sj, sk}};
    seen[idx(si, sj, sk)] = 1;
    std::size_t columns = 0;
    while (!queue.empty()) {
      const auto [i, j, k] = queue.front();
      queue.pop_front();
      auto& c = column[static_cast<std::size_t>(j) * nx + i];
      if (!c) c = 1, ++columns;
      const int nb[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
      for (const auto& d : nb) {
        const int a = i + d[0], b = j + d[1], e = k + d[2];
        if (a < 0 || b < 0 || e < 0 || a >= nx || b >= ny || e >= nz) continue;
        const std::size_t n = idx(a, b, e);
        if (!free[n] || seen[n]) continue;
        seen[n] = 1;
        queue.push_back({a, b, e});
      }
    }
    fraction = static_cast<double>(columns) / static_cast<double>(nx * ny);
  }
  if (reachable_fraction) *reachable_fraction = fraction;
  if (fraction < spec.min_reachable_fraction) {
    out.rule = "no_safe_path";
    out.detail = "safe cells reachable from the start cover " + fmt(100.0 * fraction) + " % of the box area, needs " +
                 fmt(100.0 * spec.min_reachable_fraction) + " %";
  }
  return out;
}

// ---- sampler ----------------------------------------------------------------

CampaignWorld sample_world(const CampaignSpec& spec, const CampaignBase& base, int index,
                           std::uint64_t campaign_seed) {
  CampaignWorld w;
  w.index = index;
  for (int attempt = 0; attempt < spec.max_attempts; ++attempt) {
    const std::uint64_t s = core::derive_seed(
        campaign_seed, "campaign.run." + std::to_string(index) + ".attempt." + std::to_string(attempt));
    core::Rng seed_rng(core::derive_seed(s, "seed")), ice_rng(core::derive_seed(s, "ice")),
        ridge_rng(core::derive_seed(s, "ridges")), chla_rng(core::derive_seed(s, "chla")),
        start_rng(core::derive_seed(s, "start")), sensor_rng(core::derive_seed(s, "sensors"));
    w.attempt = attempt;
    w.run_seed = seed_rng.next() >> 33;
    w.world = base.world;
    w.ridge_yaw_deg.clear();
    for (const auto& r : base.world.ridges) w.ridge_yaw_deg.push_back(core::rad_to_deg(r.yaw));
    if (spec.h0) w.world.fractal.h0 = spec.h0->draw(ice_rng);
    if (spec.r0) w.world.fractal.r0 = spec.r0->draw(ice_rng);
    if (spec.rr) w.world.fractal.rr = spec.rr->draw(ice_rng);
    if (spec.ridges) {
      const auto& d = *spec.ridges;
      const int n = static_cast<int>(d.count.draw(ridge_rng));
      w.world.ridges.clear();
      w.ridge_yaw_deg.clear();
      for (int i = 0; i < n; ++i) {
        Ridge r;
        r.center = draw3(d.center, ridge_rng);
        w.ridge_yaw_deg.push_back(d.yaw_deg.draw(ridge_rng));
        r.yaw = core::deg_to_rad(w.ridge_yaw_deg.back());
        r.semi_axes = draw3(d.semi_axes, ridge_rng);
        r.drift = base.world.ridge_drift;
        w.world.ridges.push_back(r);
      }
    }
    if (spec.chla) {
      const auto& d = *spec.chla;
      const int n = static_cast<int>(d.count.draw(chla_rng));
      w.world.chla_blobs.clear();
      for (int i = 0; i < n; ++i) {
        ChlaBlob b;
        b.center = draw3(d.center, chla_rng);
        b.lengthscales = draw3(d.lengthscales, chla_rng);
        b.amplitude = d.amplitude.draw(chla_rng);
        w.world.chla_blobs.push_back(b);
      }
    }
    w.start_position = spec.start_position ? draw3(*spec.start_position, start_rng) : base.start_position;
    w.start_heading_deg = spec.start_heading_deg ? spec.start_heading_deg->draw(start_rng) : base.start_heading_deg;
    w.sensors.clear();
    for (const auto& [key, d] : spec.sensors) w.sensors[key] = d.draw(sensor_rng);

    const World world = build_world(w.world, world_seed(w.run_seed));
    w.ice_max_draft_m = world.ice.max_draft();
    w.ice_mean_draft_m = world.ice.mean_draft();
    Rejection rej = check_world(spec, base, world, w.start_position, w.start_heading_deg, &w.reachable_fraction);
    if (rej.rule.empty()) {
      w.accepted = true;
      return w;
    }
    rej.attempt = attempt;
    w.rejections.push_back(rej);
  }
  w.accepted = false;
  return w;
}

// ---- the run config ---------------------------------------------------------

namespace {

YAML::Node vec_node(const Eigen::Vector3d& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(num_node(v[i]));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node vec_node(const Eigen::Vector2d& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 2; ++i) n.push_back(num_node(v[i]));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

// root[a][b]... = value, creating maps on the way.
void set_path(YAML::Node root, const std::string& dotted, const YAML::Node& value) {
  std::vector<std::string> keys;
  std::size_t p = 0;
  while (true) {
    const std::size_t q = dotted.find('.', p);
    keys.push_back(dotted.substr(p, q == std::string::npos ? std::string::npos : q - p));
    if (q == std::string::npos) break;
    p = q + 1;
  }
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    YAML::Node next = chain.back()[keys[i]];
    if (!next.IsMap()) {
      chain.back()[keys[i]] = YAML::Node(YAML::NodeType::Map);
      next.reset(chain.back()[keys[i]]);
    }
    chain.push_back(next);
  }
  chain.back()[keys.back()] = value;
}

}  // namespace

std::string campaign_run_config(const CampaignSpec& spec, const CampaignBase& base, const CampaignWorld& w,
                                const std::string& planner, const std::vector<std::string>& sets) {
  core::ConfigDocument doc = core::ConfigDocument::from_string(base.doc.dump(), base.doc.file());
  YAML::Node root = doc.root();
  root["seed"] = static_cast<std::int64_t>(w.run_seed);
  if (spec.end_time_s) set_path(root, "clock.end_time", num_node(*spec.end_time_s));
  if (w.world.ice_source == IceSource::Fractal) {
    set_path(root, "world.ice.h0", num_node(w.world.fractal.h0));
    set_path(root, "world.ice.r0", num_node(w.world.fractal.r0));
    set_path(root, "world.ice.rr", num_node(w.world.fractal.rr));
  }
  if (spec.ridges) {
    YAML::Node ridges(YAML::NodeType::Sequence);
    for (std::size_t i = 0; i < w.world.ridges.size(); ++i) {
      const Ridge& r = w.world.ridges[i];
      YAML::Node n;
      n["center"] = vec_node(r.center);
      n["semi_axes"] = vec_node(r.semi_axes);
      n["yaw_deg"] = num_node(w.ridge_yaw_deg[i]);
      if (r.drift != base.world.ridge_drift) n["drift"] = vec_node(r.drift);
      n.SetStyle(YAML::EmitterStyle::Flow);
      ridges.push_back(n);
    }
    set_path(root, "world.ridges", ridges);
  }
  if (spec.chla) {
    YAML::Node blobs(YAML::NodeType::Sequence);
    for (const auto& b : w.world.chla_blobs) {
      YAML::Node n;
      n["center"] = vec_node(b.center);
      n["lengthscales"] = vec_node(b.lengthscales);
      n["amplitude"] = num_node(b.amplitude);
      n.SetStyle(YAML::EmitterStyle::Flow);
      blobs.push_back(n);
    }
    set_path(root, "world.chla.blobs", blobs);
  }
  if (spec.start_position) set_path(root, "vehicle.initial.position", vec_node(w.start_position));
  if (spec.start_heading_deg) {
    Eigen::Vector3d att(0, 0, w.start_heading_deg);
    const YAML::Node old = root["vehicle"] && root["vehicle"]["initial"] ? root["vehicle"]["initial"]["attitude_deg"] : YAML::Node();
    if (old) core::convert_node(old, att);
    att.z() = w.start_heading_deg;
    set_path(root, "vehicle.initial.attitude_deg", vec_node(att));
  }
  for (const auto& [key, v] : w.sensors) set_path(root, key, num_node(v));
  set_path(root, "planner.kind", YAML::Node(planner));
  for (const auto& s : sets) doc.apply_override(s);
  return doc.dump();
}

std::vector<std::pair<std::string, double>> world_parameters(const CampaignWorld& w, int max_ridges, int max_blobs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<std::string, double>> p{
      {"h0", w.world.fractal.h0},
      {"r0", w.world.fractal.r0},
      {"rr", w.world.fractal.rr},
      {"ice_mean_draft_m", w.ice_mean_draft_m},
      {"ice_max_draft_m", w.ice_max_draft_m},
      {"ridges", static_cast<double>(w.world.ridges.size())},
      {"blobs", static_cast<double>(w.world.chla_blobs.size())},
      {"start_x", w.start_position.x()},
      {"start_y", w.start_position.y()},
      {"start_z", w.start_position.z()},
      {"start_heading_deg", w.start_heading_deg},
      {"reachable_fraction", w.reachable_fraction},
  };
  for (const auto& [key, v] : w.sensors) p.emplace_back(key.substr(key.rfind(".sensors.") + 9), v);
  for (int i = 0; i < max_ridges; ++i) {
    const bool has = i < static_cast<int>(w.world.ridges.size());
    const std::string n = "ridge" + std::to_string(i + 1) + "_";
    const Ridge* r = has ? &w.world.ridges[static_cast<std::size_t>(i)] : nullptr;
    p.emplace_back(n + "x", r ? r->center.x() : nan);
    p.emplace_back(n + "y", r ? r->center.y() : nan);
    p.emplace_back(n + "z", r ? r->center.z() : nan);
    p.emplace_back(n + "yaw_deg", r ? w.ridge_yaw_deg[static_cast<std::size_t>(i)] : nan);
    p.emplace_back(n + "a", r ? r->semi_axes.x() : nan);
    p.emplace_back(n + "b", r ? r->semi_axes.y() : nan);
    p.emplace_back(n + "c", r ? r->semi_axes.z() : nan);
  }
  for (int i = 0; i < max_blobs; ++i) {
    const bool has = i < static_cast<int>(w.world.chla_blobs.size());
    const std::string n = "blob" + std::to_string(i + 1) + "_";
    const ChlaBlob* b = has ? &w.world.chla_blobs[static_cast<std::size_t>(i)] : nullptr;
    p.emplace_back(n + "x", b ? b->center.x() : nan);
    p.emplace_back(n + "y", b ? b->center.y() : nan);
    p.emplace_back(n + "z", b ? b->center.z() : nan);
    p.emplace_back(n + "lx", b ? b->lengthscales.x() : nan);
    p.emplace_back(n + "ly", b ? b->lengthscales.y() : nan);
    p.emplace_back(n + "lz", b ? b->lengthscales.z() : nan);
    p.emplace_back(n + "amplitude", b ? b->amplitude : nan);
  }
  return p;
}

// ---- statistics -------------------------------------------------------------

std::array<double, 2> wilson_interval95(long k, long n) {
  const double z = 1.959963984540054;
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn;
  const double denom = 1.0 + z * z / nn;
  const double centre = (p + z * z / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double clopper_pearson_upper95(long k, long n) {
  if (k >= n) return 1.0;
  // P(X <= k | n, p), summed in log space; decreasing in p.
  auto cdf = [&](double p) {
    double sum = 0.0;
    for (long i = 0; i <= k; ++i) {
      const double log_term = std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) +
                              i * std::log(p) + (n - i) * std::log1p(-p);
      sum += std::exp(log_term);
    }
    return sum;
  };
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) > 0.05 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace floe::world
