#include "floe/planning/plan_sequence.hpp"

#include <cmath>
#include <sstream>

#include "floe/core/json.hpp"
#include "floe/core/limits.hpp"

namespace floe::planning {

namespace {

using floe::core::ConfigError;
using floe::core::ConfigReader;

constexpr const char* kFormat = "floe-plan-sequence";
constexpr int kVersion = 1;

Plan read_previous(ConfigReader r, int steps) {
  Plan p;
  r.required("t0", p.t0, floe::core::in_range(-1e9, 1e9));
  r.required("dt", p.dt, floe::core::in_range(floe::core::limits::kMinStep, floe::core::limits::kMaxStep));
  p.initial_state = read_state_field(r, "initial_state");
  p.inputs = read_input_rows_field(r, "inputs", steps);
  p.states = rollout(p.initial_state, p.inputs, p.dt);
  r.finish();
  return p;
}

std::string previous_json(const Plan& p) {
  floe::core::JsonWriter w;
  w.begin_object().field("t0", p.t0).field("dt", p.dt);
  w.field("initial_state", Eigen::VectorXd(p.initial_state));
  w.key("inputs").rows(p.inputs.transpose());
  w.end_object();
  return w.str();
}

const Horizon& horizon_of(const SequenceEntry& e) { return e.ltp ? e.ltp->horizon : e.stp->horizon; }

}  // namespace

PlanSequence parse_plan_sequence(const floe::core::ConfigDocument& document) {
  ConfigReader root = document.reader();
  PlanSequence seq;
  std::string format;
  root.required("format", format, floe::core::one_of({kFormat}));
  int version = 0;
  root.required("version", version, floe::core::int_in_range(kVersion, kVersion));
  root.required_enum("kind", seq.kind,
                     std::vector<std::pair<std::string, ProblemKind>>{{"ltp", ProblemKind::Ltp}, {"stp", ProblemKind::Stp}});
  root.optional("source", seq.source);
  root.optional("certify_reference", seq.certify_reference);
  root.optional("ice_recovery", seq.ice_recovery);
  root.sequence(
      "problems",
      [&](ConfigReader& item, std::size_t i) {
        SequenceEntry e;
        item.required("t", e.t, floe::core::in_range(-1e9, 1e9));
        if (!seq.entries.empty() && !(e.t > seq.entries.back().t))
          item.fail("t", "a time after the previous problem's (" + std::to_string(seq.entries.back().t) + " s)",
                    std::to_string(e.t));
        ProblemFile problem = parse_problem(item.section("problem"));
        if (problem.kind != seq.kind)
          throw ConfigError(item.file() + ": " + item.path_of("problem") + ".kind: expected " +
                            (seq.kind == ProblemKind::Ltp ? "ltp" : "stp") + " (the sequence's kind), got " +
                            (problem.kind == ProblemKind::Ltp ? "ltp" : "stp"));
        e.ltp = std::move(problem.ltp);
        e.stp = std::move(problem.stp);
        if (e.ltp) e.gp = gp_data_of(e.ltp->gp);
        if (item.has("previous")) {
          e.previous = read_previous(item.section("previous"), horizon_of(e).steps);
          if (!(e.previous->t0 <= e.t))
            item.fail("previous", "an answer posed at or before t = " + std::to_string(e.t) + " s",
                      "t0 = " + std::to_string(e.previous->t0));
        }
        item.finish();
        seq.entries.push_back(std::move(e));
        (void)i;
      },
      true);
  if (seq.entries.empty()) root.fail("problems", "at least one problem", "an empty sequence");
  root.finish();
  return seq;
}

PlanSequence load_plan_sequence(const std::string& path) {
  return parse_plan_sequence(floe::core::ConfigDocument::load_file(path));
}

void write_plan_sequence_head(std::ostream& out, const PlanSequence& seq) {
  floe::core::JsonWriter head;
  head.begin_object().field("format", kFormat).field("version", kVersion);
  head.field("kind", seq.kind == ProblemKind::Ltp ? "ltp" : "stp").field("source", seq.source);
  head.field("certify_reference", seq.certify_reference).field("ice_recovery", seq.ice_recovery);
  std::string h = head.end_object().str();
  h.pop_back();  // the closing brace: the problems follow
  out << h << ",\"problems\":[";
}

void write_plan_sequence_entry(std::ostream& out, const SequenceEntry& e, bool first) {
  floe::core::JsonWriter t;
  t.begin_object().field("t", e.t).end_object();
  std::string ts = t.str();
  ts.pop_back();
  out << (first ? "\n" : ",\n") << ts;
  if (e.previous) out << ",\"previous\":" << previous_json(*e.previous);
  out << ",\"problem\":" << (e.ltp ? problem_json(*e.ltp, e.gp) : problem_json(*e.stp, e.gp)) << "}";
}

void write_plan_sequence_end(std::ostream& out) { out << "\n]}\n"; }

std::string plan_sequence_json(const PlanSequence& seq) {
  std::ostringstream out;
  write_plan_sequence_head(out, seq);
  for (std::size_t i = 0; i < seq.entries.size(); ++i) write_plan_sequence_entry(out, seq.entries[i], i == 0);
  write_plan_sequence_end(out);
  return out.str();
}

std::vector<SequenceSolve> solve_plan_sequence(const PlanSequence& seq, const SolverOptions& options, WarmStart mode) {
  std::vector<SequenceSolve> out;
  out.reserve(seq.entries.size());
  if (seq.kind == ProblemKind::Stp) {
    StpPlannerSettings settings;
    settings.certify_reference = seq.certify_reference;
    settings.ice_recovery = seq.ice_recovery;
    settings.warm_start = mode;
    StpPlanner planner(options, settings);
    for (const SequenceEntry& e : seq.entries) {
      if (!e.previous) planner.reset();
      const bool warm = mode != WarmStart::Off && planner.has_warm_start();
      SequenceSolve s;
      s.solution = planner.step(*e.stp, e.t).solution;
      s.warm_primal = warm;
      s.warm_dual = s.solution.warm;
      out.push_back(std::move(s));
    }
    return out;
  }
  NlpSolver solver(options);
  std::optional<Plan> own;  // this function's previous answer (start 0), as a plan
  Multipliers own_duals;
  for (const SequenceEntry& e : seq.entries) {
    const LtpProblem& p = *e.ltp;
    const ShootingProblem sp = make_shooting_problem(p, options.gp_threads);
    const int n = p.horizon.steps;
    InputMatrix guess = default_initial_inputs(p.constraints, n);
    const Multipliers* duals = nullptr;
    Multipliers shifted_duals;
    SequenceSolve s;
    if (mode != WarmStart::Off && e.previous) {
      const int shift = steps_elapsed(*e.previous, e.t);
      guess = shift_plan(*e.previous, shift, p.constraints).inputs;
      s.warm_primal = true;
      // The multipliers belong to the plan in force only when it is this
      // function's previous answer (the same inputs to round-off).
      const bool same_plan = own && e.previous->steps() == own->steps() && std::abs(e.previous->t0 - own->t0) < 1e-9 &&
                             (e.previous->inputs - own->inputs).cwiseAbs().maxCoeff() < 1e-6;
      const int ridges = static_cast<int>(p.constraints.ridges.size());
      if (mode == WarmStart::PrimalDual && same_plan && own_duals.fits(n, ridges)) {
        shifted_duals = shift_multipliers(own_duals, shift, n, ridges);
        duals = &shifted_duals;
      }
    }
    s.solution = solver.solve(sp, guess, duals);
    s.warm_dual = s.solution.warm;
    own.reset();
    own_duals = Multipliers{};
    if (is_feasible(s.solution)) {
      Plan plan;
      plan.t0 = e.t;
      plan.dt = p.horizon.dt;
      plan.initial_state = p.state;
      plan.inputs = s.solution.inputs;
      plan.states = s.solution.states;
      own = std::move(plan);
      own_duals = s.solution.duals;
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace floe::planning
