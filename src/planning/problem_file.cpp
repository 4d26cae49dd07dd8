#include "floe/planning/problem_file.hpp"

#include <cmath>
#include <sstream>

#include "floe/core/angles.hpp"
#include "floe/core/json.hpp"
#include "floe/core/limits.hpp"

namespace floe::planning {

namespace {

using floe::core::ConfigError;
using floe::core::ConfigReader;
namespace limits = floe::core::limits;

constexpr double kHalfPi = floe::core::kPi / 2.0;

// The node as short flow-style YAML for the "got ..." part ("[3, 2]").
std::string flow(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  YAML::Emitter out;
  out << YAML::Flow << node;
  std::string text = out.c_str();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return node.IsScalar() ? "'" + text + "'" : text;
}

template <std::size_t N>
std::array<double, N> read_numbers(const ConfigReader& r, const std::string& key) {
  if (!r.has(key)) r.fail(key, floe::core::type_name<std::array<double, N>>(), "nothing (the key is missing)");
  const YAML::Node node = r.raw(key);
  std::array<double, N> a{};
  if (!floe::core::convert_node(node, a)) r.fail(key, floe::core::type_name<std::array<double, N>>(), flow(node));
  return a;
}

// As floe::core::in_range writes its limits (12 significant digits).
std::string number_text(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

// "|x|, |y| <= 1e+07 m, |z| <= 11000 m": the position limits as text.
std::string position_limits() {
  return "|x|, |y| <= " + number_text(limits::kMaxHorizontal) + " m, |z| <= " + number_text(limits::kMaxDepth) + " m";
}

bool position_ok(double x, double y, double z) {
  return std::abs(x) <= limits::kMaxHorizontal && std::abs(y) <= limits::kMaxHorizontal &&
         std::abs(z) <= limits::kMaxDepth;
}

Eigen::Vector3d read_position(const ConfigReader& r, const std::string& key) {
  const auto a = read_numbers<3>(r, key);
  if (!position_ok(a[0], a[1], a[2])) r.fail(key, "[x, y, z] with " + position_limits(), flow(r.raw(key)));
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

Eigen::Vector3d read_semi_axes(const ConfigReader& r, const std::string& key) {
  const auto a = read_numbers<3>(r, key);
  for (const double v : a)
    if (!(v >= limits::kMinLength && v <= limits::kMaxLength))
      r.fail(key,
             "a sequence of 3 numbers in [" + number_text(limits::kMinLength) + ", " + number_text(limits::kMaxLength) +
                 "] m",
             flow(r.raw(key)));
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

Eigen::Vector3d read_weights3(const ConfigReader& r, const std::string& key) {
  const auto a = read_numbers<3>(r, key);
  for (const double v : a)
    if (!(v >= 0 && v <= limits::kMaxWeight))
      r.fail(key, "a sequence of 3 numbers in [0, " + number_text(limits::kMaxWeight) + "]", flow(r.raw(key)));
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

floe::core::Check<double> weight() { return floe::core::in_range(0.0, limits::kMaxWeight); }

// [lo, hi] with lo <= hi, both in [min, max] (`open`: in (min, max));
// `range` is the limit as text for the message.
Interval read_interval(const ConfigReader& r, const std::string& key, double min, double max, bool open,
                       const std::string& range) {
  const auto a = read_numbers<2>(r, key);
  if (a[0] > a[1]) r.fail(key, "[lo, hi] with lo <= hi", flow(r.raw(key)));
  const bool ok = open ? (a[0] > min && a[1] < max) : (a[0] >= min && a[1] <= max);
  if (!ok) r.fail(key, "[lo, hi] with " + range, flow(r.raw(key)));
  return Interval{a[0], a[1]};
}

// Rows [u, q, r]; `rows` >= 0 demands that many.
// Rows [u, q, r]; `rows` >= 0 demands that many, else 1..max_rows.
InputMatrix read_input_rows(const ConfigReader& r, const std::string& key, int rows, const std::string& rows_text,
                            int max_rows) {
  const YAML::Node node = r.raw(key);
  if (!node.IsSequence() || node.size() == 0)
    r.fail(key, rows >= 0 ? rows_text : "a non-empty sequence of [u, q, r] rows", flow(node));
  if (rows >= 0 && static_cast<int>(node.size()) != rows)
    r.fail(key, rows_text, std::to_string(node.size()) + " rows");
  if (rows < 0 && node.size() > static_cast<std::size_t>(max_rows))
    r.fail(key, "at most " + std::to_string(max_rows) + " rows of [u, q, r]", std::to_string(node.size()) + " rows");
  InputMatrix m(3, static_cast<Eigen::Index>(node.size()));
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string at = r.file() + ": " + r.path_of(key) + "[" + std::to_string(i) + "]: expected [u, q, r] ";
    std::array<double, 3> a{};
    if (!floe::core::convert_node(node[i], a))
      throw ConfigError(at + "(a sequence of 3 finite numbers), got " + flow(node[i]));
    if (!(std::abs(a[0]) <= limits::kMaxSurge && std::abs(a[1]) <= limits::kMaxRate &&
          std::abs(a[2]) <= limits::kMaxRate))
      throw ConfigError(at + "with |u| <= " + number_text(limits::kMaxSurge) + " m/s, |q|, |r| <= " +
                        number_text(limits::kMaxRate) + " rad/s, got " + flow(node[i]));
    m.col(static_cast<Eigen::Index>(i)) = Eigen::Vector3d(a[0], a[1], a[2]);
  }
  return m;
}

Constraints read_constraints(const ConfigReader& root) {
  Constraints c;
  ConfigReader b = root.section("bounds");
  const std::string h = number_text(limits::kMaxHorizontal), d = number_text(limits::kMaxDepth);
  c.bounds.x = read_interval(b, "x", -limits::kMaxHorizontal, limits::kMaxHorizontal, false, "|lo|, |hi| <= " + h + " m");
  c.bounds.y = read_interval(b, "y", -limits::kMaxHorizontal, limits::kMaxHorizontal, false, "|lo|, |hi| <= " + h + " m");
  c.bounds.z = read_interval(b, "z", -limits::kMaxDepth, limits::kMaxDepth, false, "|lo|, |hi| <= " + d + " m");
  c.bounds.theta = read_interval(b, "theta", -limits::kMaxPitchBound, limits::kMaxPitchBound, true,
                                 "-89 deg < lo <= hi < 89 deg (+-" + number_text(limits::kMaxPitchBound) + " rad)");
  c.bounds.u = read_interval(b, "u", 0.0, limits::kMaxSurge, false,
                             "0 < lo <= hi <= " + number_text(limits::kMaxSurge) + " m/s");
  if (!(c.bounds.u.lo > 0))
    b.fail("u", "[lo, hi] with 0 < lo <= hi <= " + number_text(limits::kMaxSurge) + " m/s", flow(b.raw("u")));
  const std::string rate = "|lo|, |hi| <= " + number_text(limits::kMaxRate) + " rad/s";
  c.bounds.q = read_interval(b, "q", -limits::kMaxRate, limits::kMaxRate, false, rate);
  c.bounds.r = read_interval(b, "r", -limits::kMaxRate, limits::kMaxRate, false, rate);
  b.finish();

  ConfigReader ice = root.section("ice");
  ice.required("draft", c.ice_draft, floe::core::in_range(0.0, limits::kMaxDepth));
  ice.required("min_clearance", c.min_clearance, floe::core::in_range(0.0, limits::kMaxDepth));
  ice.finish();

  const YAML::Node ridges = root.raw("ridges");
  if (ridges.IsSequence() && ridges.size() > limits::kMaxRidges)
    root.fail("ridges", "at most " + std::to_string(limits::kMaxRidges) + " ridges",
              std::to_string(ridges.size()));
  root.sequence("ridges", [&](ConfigReader& item, std::size_t) {
    Ridge ridge;
    ridge.center = read_position(item, "center");
    ridge.semi_axes = read_semi_axes(item, "semi_axes");
    c.ridges.push_back(ridge);
  });
  return c;
}

State read_state(const ConfigReader& root, const std::string& key = "state") {
  const auto a = read_numbers<5>(root, key);
  if (!(position_ok(a[0], a[1], a[2]) && std::abs(a[3]) < kHalfPi && std::abs(a[4]) <= limits::kMaxHeading))
    root.fail(key,
              "[x, y, z, theta, psi] with " + position_limits() + ", |theta| < pi/2, |psi| <= " +
                  number_text(limits::kMaxHeading) + " rad",
              flow(root.raw(key)));
  State s;
  s << a[0], a[1], a[2], a[3], a[4];
  return s;
}

floe::core::Check<double> step_length() {
  return floe::core::in_range(limits::kMinStep, limits::kMaxStep);
}

Horizon read_horizon(const ConfigReader& root) {
  Horizon h;
  ConfigReader r = root.section("horizon");
  r.required("steps", h.steps, floe::core::int_in_range(1, limits::kMaxHorizonSteps));
  r.required("dt", h.dt, step_length());
  r.finish();
  return h;
}

std::optional<InputMatrix> read_initial_inputs(const ConfigReader& root, int steps) {
  if (!root.has("initial_inputs")) {
    root.raw("initial_inputs");
    return std::nullopt;
  }
  return read_input_rows(root, "initial_inputs", steps,
                         std::to_string(steps) + " rows of [u, q, r] (horizon.steps)", steps);
}

}  // namespace

State read_state_field(const ConfigReader& reader, const std::string& key) {
  if (!reader.has(key)) reader.fail(key, "[x, y, z, theta, psi]", "nothing (the key is missing)");
  return read_state(reader, key);
}

InputMatrix read_input_rows_field(const ConfigReader& reader, const std::string& key, int rows) {
  if (!reader.has(key)) reader.fail(key, std::to_string(rows) + " rows of [u, q, r]", "nothing (the key is missing)");
  return read_input_rows(reader, key, rows, std::to_string(rows) + " rows of [u, q, r]", rows);
}

ProblemFile parse_problem(const floe::core::ConfigDocument& document) { return parse_problem(document.reader()); }

ProblemFile parse_problem(ConfigReader root) {
  ProblemFile file;
  root.required_enum("kind", file.kind, std::vector<std::pair<std::string, ProblemKind>>{{"ltp", ProblemKind::Ltp}, {"stp", ProblemKind::Stp}});

  if (file.kind == ProblemKind::Ltp) {
    LtpProblem p;
    ConfigReader gp = root.section("gp");
    p.gp = floe::gp::load_gp_object(gp);
    gp.finish();
    p.state = read_state(root);
    p.constraints = read_constraints(root);
    p.horizon = read_horizon(root);
    ConfigReader w = root.section("weights");
    w.required("variance", p.weights.variance, weight());
    w.required("mean", p.weights.mean, weight());
    p.weights.input = read_weights3(w, "input");
    // Optional (absent: the paper's objective): the Bloom level-set term.
    w.optional_enum("objective", p.weights.objective,
                    std::vector<std::pair<std::string, LtpObjective>>{{"paper", LtpObjective::Paper},
                                                                      {"bloom", LtpObjective::Bloom}});
    w.optional("level_set", p.weights.level_set, weight());
    w.optional("level", p.weights.level, floe::core::in_range(-1e4, 1e4));
    w.finish();
    p.initial_inputs = read_initial_inputs(root, p.horizon.steps);
    file.ltp = std::move(p);
  } else {
    StpProblem p;
    // The STP's objective needs no GP, but `gp` is a common field of every
    // problem file: required and checked as for the LTP.
    ConfigReader gp = root.section("gp");
    floe::gp::load_gp_object(gp);
    gp.finish();
    p.state = read_state(root);
    p.constraints = read_constraints(root);
    p.horizon = read_horizon(root);
    ConfigReader ref = root.section("reference");
    p.reference.inputs = read_input_rows(ref, "inputs", -1, "", limits::kMaxReferenceRows);
    ref.required("dt", p.reference.dt, step_length());
    // Past the reference's end the last row is held: an offset beyond it is legal but bounded.
    ref.required("offset", p.reference.offset,
                 floe::core::in_range(0.0, static_cast<double>(limits::kMaxReferenceRows) * limits::kMaxStep));
    ref.finish();
    ConfigReader w = root.section("weights");
    p.tracking = read_weights3(w, "tracking");
    w.finish();
    p.initial_inputs = read_initial_inputs(root, p.horizon.steps);
    file.stp = std::move(p);
  }
  root.finish();
  return file;
}

ProblemFile load_problem_file(const std::string& path) {
  return parse_problem(floe::core::ConfigDocument::load_file(path));
}

floe::gp::GaussianProcess GpData::build() const {
  floe::gp::GaussianProcess gp(hyper, prior);
  for (Eigen::Index i = 0; i < X.cols(); ++i) gp.add_sample(X.col(i), y[i]);
  return gp;
}

GpData gp_data_of(const floe::gp::GaussianProcess& gp) {
  GpData d;
  d.hyper = gp.hyperparameters();
  d.prior = gp.prior_mean();
  const std::vector<floe::gp::Sample> samples = gp.samples();
  d.X.resize(3, static_cast<Eigen::Index>(samples.size()));
  d.y.resize(static_cast<Eigen::Index>(samples.size()));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    d.X.col(static_cast<Eigen::Index>(i)) = samples[i].position;
    d.y[static_cast<Eigen::Index>(i)] = samples[i].value;
  }
  return d;
}

namespace {

void write_vec(floe::core::JsonWriter& w, const std::string& key, const Eigen::VectorXd& v) { w.field(key, v); }

void write_interval(floe::core::JsonWriter& w, const std::string& key, const Interval& i) {
  w.field(key, std::vector<double>{i.lo, i.hi});
}

void write_common(floe::core::JsonWriter& w, const GpData& gp, const State& state, const Constraints& c,
                  const Horizon& h) {
  w.key("gp").begin_object();
  w.field("signal_std", gp.hyper.signal_std);
  write_vec(w, "lengthscales", gp.hyper.lengthscales);
  w.field("noise_std", gp.hyper.noise_std);
  w.key("prior_mean").begin_object();
  if (gp.prior.kind == floe::gp::PriorMean::Kind::Gaussian) {
    w.field("type", "gaussian");
    w.field("amplitude", gp.prior.amplitude);
    write_vec(w, "center", gp.prior.center);
    write_vec(w, "lengthscales", gp.prior.lengthscales);
  } else {
    w.field("type", "constant");
    w.field("value", gp.prior.value);
  }
  w.end_object();
  w.key("X").rows(gp.X.transpose());
  write_vec(w, "y", gp.y);
  w.end_object();
  write_vec(w, "state", state);
  w.key("bounds").begin_object();
  write_interval(w, "x", c.bounds.x);
  write_interval(w, "y", c.bounds.y);
  write_interval(w, "z", c.bounds.z);
  write_interval(w, "theta", c.bounds.theta);
  write_interval(w, "u", c.bounds.u);
  write_interval(w, "q", c.bounds.q);
  write_interval(w, "r", c.bounds.r);
  w.end_object();
  w.key("ice").begin_object().field("draft", c.ice_draft).field("min_clearance", c.min_clearance).end_object();
  w.key("ridges").begin_array();
  for (const Ridge& r : c.ridges) {
    w.begin_object();
    write_vec(w, "center", r.center);
    write_vec(w, "semi_axes", r.semi_axes);
    w.end_object();
  }
  w.end_array();
  w.key("horizon").begin_object().field("steps", h.steps).field("dt", h.dt).end_object();
}

}  // namespace

std::string problem_json(const LtpProblem& p, const GpData& gp) {
  floe::core::JsonWriter w;
  w.begin_object().field("kind", "ltp");
  write_common(w, gp, p.state, p.constraints, p.horizon);
  w.key("weights").begin_object().field("variance", p.weights.variance).field("mean", p.weights.mean);
  write_vec(w, "input", p.weights.input);
  if (p.weights.objective == LtpObjective::Bloom)
    w.field("objective", "bloom").field("level_set", p.weights.level_set).field("level", p.weights.level);
  w.end_object();
  if (p.initial_inputs) w.key("initial_inputs").rows(p.initial_inputs->transpose());
  w.end_object();
  return w.str();
}

std::string problem_json(const StpProblem& p, const GpData& gp) {
  floe::core::JsonWriter w;
  w.begin_object().field("kind", "stp");
  write_common(w, gp, p.state, p.constraints, p.horizon);
  w.key("reference").begin_object();
  w.key("inputs").rows(p.reference.inputs.transpose());
  w.field("dt", p.reference.dt).field("offset", p.reference.offset);
  w.end_object();
  w.key("weights").begin_object();
  write_vec(w, "tracking", p.tracking);
  w.end_object();
  if (p.initial_inputs) w.key("initial_inputs").rows(p.initial_inputs->transpose());
  w.end_object();
  return w.str();
}

std::string answer_json(const Solution& s) {
  floe::core::JsonWriter w;
  w.begin_object();
  w.field("status", to_string(s.status));
  w.field("objective", s.objective);
  w.field("iterations", s.iterations);
  w.field("solve_time_s", s.solve_time_s);
  w.key("inputs").rows(s.inputs.transpose());
  w.key("states").rows(s.states.transpose());
  w.field("max_constraint_violation", s.max_constraint_violation);
  w.end_object();
  return w.str();
}

}  // namespace floe::planning
