// floe log export-plans RUN_DIR: the LTP or STP problems a recorded mission
// posed, in order, each with the answer in force before it, as a plan
// sequence (planning/plan_sequence.hpp, README.md "Plan sequence files") for
// `floe plan --warm`.
//
// The bus carries every input of a planner solve, so the problems are
// rebuilt from run.lcmlog and the run's config.yaml the way floe-ltp and
// floe-stp build them (nothing extra is recorded, and any recorded run can
// be exported):
//   - constraints: the planner block with the latest usable ICE_ALTITUDE
//     and RIDGE_DETECTIONS message posed before the solve's time t
//     (lockstep delivers a tick's messages at the next tick);
//   - STP: eta_check from PLANNER_REFERENCE at t (floe-stp publishes the
//     state it planned from), the reference from the LTP plans in force at t
//     (posed before t, valid_from <= t; the safe fallback once stale);
//   - LTP: eta from the plan when it is a fresh solve (its initial state),
//     otherwise ltp_start_state from the latest PLANNER_REFERENCE and
//     VEHICLE_STATE before t; the GP replica rebuilt from GP_MODEL up to
//     the plan's gp_version and checked against its gp_checksum; the
//     weights from the ltp block's schedule at the model's size.
// The export checks itself: a rebuilt GP whose checksum differs from the
// plan's, or an STP state missing from the log, is an error (exit 1).
#include <floe_msgs/gp_model_t.hpp>
#include <floe_msgs/ice_altitude_t.hpp>
#include <floe_msgs/plan_t.hpp>
#include <floe_msgs/planner_reference_t.hpp>
#include <floe_msgs/ridge_detections_t.hpp>
#include <floe_msgs/vehicle_state_t.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

#include "floe/core/args.hpp"
#include "floe/core/error.hpp"
#include "floe/core/input_age.hpp"
#include "floe/gp/config.hpp"
#include "floe/planning/config.hpp"
#include "floe/planning/ltp_session.hpp"
#include "floe/planning/plan_sequence.hpp"
#include "floe/planning/stp_tracker.hpp"
#include "floe/runtime/channels.hpp"
#include "floe/runtime/gp_link.hpp"
#include "floe/runtime/log.hpp"
#include "floe/runtime/run_config.hpp"
#include "floe/runtime/planner_link.hpp"
#include "log_export_plans.hpp"

namespace floe::app {

namespace {

namespace ch = floe::runtime::channels;
namespace fp = floe::planning;
using floe::runtime::decode_record;
using floe::runtime::utime_to_seconds;

const char* const kSynopsis = "floe log export-plans RUN_DIR [--planner stp|ltp] [--out FILE.json] [--from T] [--count N]";

// A channel's messages in log order, with the latest one posed before t.
template <class Msg>
struct Stream {
  std::vector<Msg> messages;
  std::size_t next = 0;
  std::optional<Msg> latest;
  // Advances to the messages with utime < t; `accept` filters (as the process does).
  template <class Accept>
  const std::optional<Msg>& before(std::int64_t t, Accept accept) {
    while (next < messages.size() && messages[next].utime < t) {
      if (accept(messages[next])) latest = messages[next];
      ++next;
    }
    return latest;
  }
  const std::optional<Msg>& before(std::int64_t t) {
    return before(t, [](const Msg&) { return true; });
  }
};

struct RunLog {
  Stream<floe_msgs::ice_altitude_t> ice;
  Stream<floe_msgs::ridge_detections_t> ridges;
  Stream<floe_msgs::planner_reference_t> references;
  Stream<floe_msgs::vehicle_state_t> vehicle;
  std::vector<floe_msgs::gp_model_t> gp;
  std::vector<floe_msgs::plan_t> ltp, stp;
};

template <class Msg>
void keep(const floe::runtime::LogRecord& r, std::vector<Msg>& out) {
  Msg m;
  if (decode_record(r, m)) out.push_back(std::move(m));
}

RunLog read_run_log(const std::string& path) {
  RunLog L;
  floe::runtime::for_each_log_record(path, [&](const floe::runtime::LogRecord& r) {
    if (r.channel == ch::kIceAltitude.name) keep(r, L.ice.messages);
    else if (r.channel == ch::kRidgeDetections.name) keep(r, L.ridges.messages);
    else if (r.channel == ch::kPlannerReference.name) keep(r, L.references.messages);
    else if (r.channel == ch::kVehicleState.name) keep(r, L.vehicle.messages);
    else if (r.channel == ch::kGpModel.name) keep(r, L.gp);
    else if (r.channel == ch::kLtpPlan.name) keep(r, L.ltp);
    else if (r.channel == ch::kStpPlan.name) keep(r, L.stp);
  });
  // Streams are read in mission time (the log is in reception order).
  const auto by_utime = [](const auto& a, const auto& b) { return a.utime < b.utime; };
  std::stable_sort(L.ice.messages.begin(), L.ice.messages.end(), by_utime);
  std::stable_sort(L.ridges.messages.begin(), L.ridges.messages.end(), by_utime);
  std::stable_sort(L.references.messages.begin(), L.references.messages.end(), by_utime);
  std::stable_sort(L.vehicle.messages.begin(), L.vehicle.messages.end(), by_utime);
  std::stable_sort(L.ltp.begin(), L.ltp.end(), by_utime);
  std::stable_sort(L.stp.begin(), L.stp.end(), by_utime);
  return L;
}

fp::Constraints constraints_at(RunLog& L, const floe::runtime::PlannerSettings& settings, std::int64_t t) {
  const auto& ice = L.ice.before(t, [](const floe_msgs::ice_altitude_t& m) { return floe::runtime::usable_ice_reading(m); });
  return floe::runtime::make_constraints(settings, ice, L.ridges.before(t));
}

fp::State state_of(const double (&s)[5]) { return fp::State(s[0], s[1], s[2], s[3], s[4]); }

}  // namespace

int run_log_export_plans(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, kSynopsis);
  if (args.help_requested()) {
    std::cout << "usage: " << kSynopsis << "\n\n"
              << "Writes the problems a recorded mission posed to one planner, in order, each with the\n"
              << "answer in force before it, as a plan sequence (README.md, Plan sequence files) that\n"
              << "`floe plan --warm FILE` solves cold and warm. They are rebuilt from RUN_DIR/run.lcmlog\n"
              << "and RUN_DIR/config.yaml as floe-ltp and floe-stp build them; the GP of every LTP\n"
              << "problem is checked against the plan's gp_checksum.\n\n"
              << "  --planner P   stp (default) or ltp\n"
              << "  --out FILE    write there (default: stdout)\n"
              << "  --from T      the first problem posed at or after mission time T s (default 0)\n"
              << "  --count N     at most N problems (default: all)\n"
              << "Exit 0 when written, 1 when the log does not reproduce the planner's inputs, 2 on bad\n"
              << "arguments or a run folder without run.lcmlog or config.yaml.\n";
    return 0;
  }
  const std::string planner = args.option("--planner").value_or("stp");
  const auto out_path = args.option("--out");
  const double from = args.number("--from", 0.0);
  const int count = args.integer("--count", -1);
  const auto pos = args.positionals(1, 1);
  if (planner != "stp" && planner != "ltp")
    throw floe::core::UsageError("--planner: expected stp or ltp, got '" + planner + "'");
  if (count == 0 || count < -1) throw floe::core::UsageError("--count: expected an integer >= 1, got " + std::to_string(count));
  const std::filesystem::path dir(pos[0]);
  const std::filesystem::path log_path = dir / "run.lcmlog", config_path = dir / "config.yaml";
  for (const auto& p : {log_path, config_path})
    if (!std::filesystem::is_regular_file(p))
      throw floe::core::InputError(p.string() + ": expected the run folder's " + p.filename().string() +
                                   ", got no such file");

  const floe::core::ConfigDocument doc = floe::core::ConfigDocument::load_file(config_path.string());
  floe::runtime::PlannerSettings settings;
  floe::runtime::load_planner_settings(doc.optional_section("planner"), settings);
  fp::LtpConfig ltp;
  fp::load_ltp_config(doc.optional_section("ltp"), ltp);
  fp::StpConfig stp;
  fp::load_stp_config(doc.optional_section("stp"), stp);
  floe::gp::GpConfig gp_config;
  floe::gp::load_gp_config(doc.optional_section("gp"), gp_config);
  RunLog L = read_run_log(log_path.string());

  fp::PlanSequence head;
  head.kind = planner == "ltp" ? fp::ProblemKind::Ltp : fp::ProblemKind::Stp;
  head.source = dir.string();
  head.certify_reference = stp.planner.certify_reference;
  head.ice_recovery = stp.planner.ice_recovery;

  std::ofstream file;
  if (out_path) {
    file.open(*out_path);
    if (!file) throw floe::core::InputError(*out_path + ": expected a file to write, got one that cannot be opened");
  }
  std::ostream& out = out_path ? static_cast<std::ostream&>(file) : std::cout;
  fp::write_plan_sequence_head(out, head);
  int written = 0;
  const std::int64_t from_us = floe::runtime::seconds_to_utime(from);
  const auto wanted = [&](std::int64_t utime) { return utime >= from_us && (count < 0 || written < count); };

  if (head.kind == fp::ProblemKind::Stp) {
    const fp::StpTrackerSettings tracker = stp.tracker(ltp);
    std::map<std::int64_t, fp::State> planned_from;  // PLANNER_REFERENCE.state by utime
    for (const auto& r : L.references.messages) planned_from[r.utime] = state_of(r.state);
    std::size_t next_ltp = 0;
    std::optional<fp::Plan> ltp_plan, previous;
    for (const floe_msgs::plan_t& m : L.stp) {
      const std::int64_t t = m.utime;
      while (next_ltp < L.ltp.size() && L.ltp[next_ltp].utime < t && L.ltp[next_ltp].valid_from_utime <= t)
        ltp_plan = floe::runtime::from_message(L.ltp[next_ltp++]);
      const auto it = planned_from.find(t);
      if (it == planned_from.end()) {
        std::cerr << "floe log export-plans: " << log_path.string() << ": no PLANNER_REFERENCE at t "
                  << utime_to_seconds(t) << " s for the STP plan posed then\n";
        return 1;
      }
      fp::Constraints constraints = constraints_at(L, settings, t);
      if (wanted(t)) {
        const double ts = utime_to_seconds(t);
        fp::SequenceEntry e;
        e.t = ts;
        e.previous = previous;
        fp::StpProblem p;
        p.state = it->second;
        p.constraints = constraints;
        p.horizon = fp::Horizon{tracker.steps, tracker.dt};
        const bool stale = ltp_plan && ts - ltp_plan->t0 > tracker.ltp_max_age;
        p.reference = fp::stp_reference(ts, ltp_plan, stale, p.state, p.constraints, tracker);
        p.tracking = tracker.tracking;
        e.stp = std::move(p);
        e.gp = fp::gp_data_of(floe::gp::GaussianProcess(gp_config.hyper, gp_config.prior));
        fp::write_plan_sequence_entry(out, e, written == 0);
        ++written;
      }
      if (m.in_force_is_new)
        previous = floe::runtime::from_message(m);
      else
        previous.reset();
    }
  } else {
    floe::runtime::GpReplica replica(gp_config.options);
    const floe::gp::GaussianProcess prior = floe::gp::make_gp(gp_config);
    std::size_t next_gp = 0;
    std::optional<fp::Plan> previous;
    for (const floe_msgs::plan_t& m : L.ltp) {
      const std::int64_t t = m.utime;
      while (m.gp_version > 0 && next_gp < L.gp.size() &&
             (!replica.ready() || static_cast<std::int64_t>(replica.version()) < m.gp_version))
        replica.apply(L.gp[next_gp++]);
      fp::Constraints constraints = constraints_at(L, settings, t);
      std::optional<fp::PlannerStateSample> sample;
      if (const auto& r = L.references.before(t)) sample = fp::PlannerStateSample{utime_to_seconds(r->utime), state_of(r->state),
                                                                               fp::Input(r->input[0], r->input[1], r->input[2])};
      std::optional<fp::State> vehicle;
      if (const auto& v = L.vehicle.before(t)) vehicle = fp::State(v->eta[0], v->eta[1], v->eta[2], v->eta[4], v->eta[5]);
      if (wanted(t)) {
        const double ts = utime_to_seconds(t);
        const floe::gp::GaussianProcess& gp = m.gp_version > 0 && replica.ready() ? replica.model() : prior;
        if (m.gp_version > 0 && (!replica.ready() || floe::runtime::model_checksum(gp) != m.gp_checksum)) {
          std::cerr << "floe log export-plans: " << log_path.string() << ": the GP rebuilt for the LTP plan at t " << ts
                    << " s (version " << m.gp_version << ") differs from the one it was planned on\n";
          return 1;
        }
        const auto eta = m.in_force_is_new ? std::optional<fp::State>(state_of(m.initial_state))
                                           : fp::ltp_start_state(ts, sample, vehicle);
        if (!eta) {
          std::cerr << "floe log export-plans: " << log_path.string() << ": no planner state before t " << ts << " s\n";
          return 1;
        }
        fp::SequenceEntry e;
        e.t = ts;
        e.previous = previous;
        fp::LtpProblem p;
        p.gp = gp;
        p.state = *eta;
        p.constraints = constraints;
        p.horizon = ltp.horizon();
        p.weights = ltp.weights.at(gp.size());
        e.gp = fp::gp_data_of(gp);
        e.ltp = std::move(p);
        fp::write_plan_sequence_entry(out, e, written == 0);
        ++written;
      }
      previous = floe::runtime::from_message(m);
    }
  }
  fp::write_plan_sequence_end(out);
  std::cerr << "floe log export-plans: " << written << " " << planner << " problems"
            << (out_path ? " written to " + *out_path : std::string()) << "\n";
  return 0;
}

}  // namespace floe::app
