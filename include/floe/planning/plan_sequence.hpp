// Plan sequences: consecutive LTP or STP problems as a mission posed them,
// each with the answer in force before it, so that warm-started solving in
// the loop can be measured on a file (`floe plan --warm`, written by
// `floe log export-plans`). Format: README.md "Plan sequence files", an extension of
// shared/spec/planning-problem.md.
//
// Loading is as strict as for a problem file (problem_file.hpp): one
// ConfigError line naming the file and the field, e.g.
//   seq.json: problems[3].problem.bounds.u: expected [lo, hi] with lo <= hi, got [3, 2]
// and every problem must be of the sequence's kind, in increasing time, with
// its previous answer (when given) posed before it and spanning its horizon.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "floe/planning/planners.hpp"
#include "floe/planning/problem_file.hpp"

namespace floe::planning {

struct SequenceEntry {
  double t = 0.0;                // s, mission time of the solve
  // The answer in force before this solve (LTP: the plan in force, which
  // the warm start shifts to t; STP: the previous call's fresh solution),
  // none for the first call and after a call without a fresh plan.
  std::optional<Plan> previous;
  std::optional<LtpProblem> ltp;  // one of them, by the sequence's kind
  std::optional<StpProblem> stp;
  GpData gp;                     // the LTP's GP as written (STP: the prior, no samples)
};

struct PlanSequence {
  ProblemKind kind = ProblemKind::Stp;
  std::string source;             // where it came from (a run folder), for people
  // STP: as floe-stp solves (stp.certify_reference, stp.ice_recovery).
  bool certify_reference = true;
  bool ice_recovery = true;
  std::vector<SequenceEntry> entries;
};

PlanSequence load_plan_sequence(const std::string& path);
PlanSequence parse_plan_sequence(const floe::core::ConfigDocument& document);
std::string plan_sequence_json(const PlanSequence& sequence);
// The same written piecewise (an exporter that holds one problem at a time):
// the head (kind, source, flags; `sequence.entries` is not read), each entry
// (`first` for the first one), the end.
void write_plan_sequence_head(std::ostream& out, const PlanSequence& sequence);
void write_plan_sequence_entry(std::ostream& out, const SequenceEntry& entry, bool first);
void write_plan_sequence_end(std::ostream& out);

// One problem solved in the loop.
struct SequenceSolve {
  Solution solution;
  bool warm_primal = false;  // started from the previous answer shifted to t
  bool warm_dual = false;    // ... with the previous solve's multipliers
};

// Solves the problems in order the way the planner processes start them,
// with `mode`:
//  - STP: StpPlanner (the reference certified when it can be, ice recovery
//    as the sequence says), its warm start taken from its own previous
//    solve; a problem without `previous` starts cold (the mission's previous
//    call had no fresh plan).
//  - LTP: start 0 alone - the one the warm start affects (the alternatives
//    start cold in every mode). Off: the spec's default guess. Primal: the
//    previous plan shifted to t. PrimalDual: the same with the multipliers
//    of this function's previous solve, when that solve's plan is the
//    previous plan (the process's rule: multipliers only for the plan they
//    belong to) and the ridges are the same.
std::vector<SequenceSolve> solve_plan_sequence(const PlanSequence& sequence, const SolverOptions& options,
                                               WarmStart mode);

}  // namespace floe::planning
