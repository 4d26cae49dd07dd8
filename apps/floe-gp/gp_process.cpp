// floe-gp: the GP spatial model learned online from the Chla samples
// (paper Sections 2.2, 3.1), distributed to the planners.
//
//   gp: {...}   # gp::load_gp_config (gp/config.hpp): the model and the
//               # process keys rate, snapshot_period, map_period, map_grid, fit_apply_delay
//
// At its rate it adds the samples that arrived (in sequence order, runtime::
// SampleSequencer: a gap - a lost sample (floe-sim's CHLA_INDEX reveals a
// lost last one), or everything before the first sample a restarted floe-gp
// sees - is asked for again on CHLA_REQUEST and
// filled by floe-sim, so a restart rebuilds the same model; data hygiene and
// the duplicate/budget policies are the library's; a stuck sensor's
// repeated values are refused first, runtime::FrozenSampleCheck) and publishes
// a DELTA on GP_MODEL; every snapshot_period (and after new hyperparameters)
// a SNAPSHOT (runtime/gp_link.hpp). Every map_period it publishes the
// posterior mean and variance on a grid (GP_MAP). With gp.fit.enabled it
// relearns the hyperparameters every fit.period_s in a background thread on
// a copy of the model, never blocking the updates; the result is applied at
// start + fit_apply_delay (lockstep waits for it there, so runs stay
// deterministic; realtime applies it as soon as it is ready after that).
#include <floe_msgs/chla_index_t.hpp>
#include <floe_msgs/chla_request_t.hpp>
#include <floe_msgs/chla_sample_t.hpp>
#include <floe_msgs/gp_map_t.hpp>
#include <floe_msgs/gp_model_t.hpp>
#include <floe_msgs/mission_event_t.hpp>

#include <algorithm>
#include <chrono>
#include <future>
#include <map>
#include <memory>

#include "floe/gp/fit.hpp"
#include "floe/gp/grid.hpp"
#include "floe/runtime/gp_link.hpp"
#include "floe/runtime/process.hpp"

namespace {

namespace channels = floe::runtime::channels;
using floe::runtime::Process;
using floe::runtime::ProcessContext;
using floe::runtime::seconds_to_utime;
using floe::runtime::utime_to_seconds;

class GpProcess : public Process {
 public:
  explicit GpProcess(const ProcessContext& ctx) : Process(ctx) {
    auto r = section();
    floe::gp::load_gp_config(r, config_);  // every key of the block
    publisher_ = std::make_unique<floe::runtime::GpPublisher>(floe::gp::make_gp(config_));
    subscribe(channels::kChlaSample, [this](const floe_msgs::chla_sample_t& m) {
      sequencer_.offer(m, utime_to_seconds(now()));
    });
    subscribe(channels::kChlaIndex, [this](const floe_msgs::chla_index_t& m) {
      sequencer_.announce(m.count, utime_to_seconds(now()));
    });
    chla_request_out_ = publishes(channels::kChlaRequest);
    subscribe(channels::kGpRequest, [this](const floe_msgs::gp_request_t&) { snapshot_requested_ = true; });
    gp_model_out_ = publishes(channels::kGpModel);
    gp_map_out_ = publishes(channels::kGpMap);
    // A task at `rate` Hz, its period checked against the clock (the key names it in an error).
    const auto task = [&](const std::string& task_name, const std::string& key, double rate,
                          std::function<void(std::int64_t)> fn) {
      add_task(task_name, rate, floe::runtime::period_for_rate(r, key, rate, run_config().clock), std::move(fn));
    };
    // Snapshot first: at t = 0 it is the replicas' starting point.
    task("snapshot", "snapshot_period", 1.0 / config_.snapshot_period,
         [this](std::int64_t t) { gp_model_out_.publish(publisher_->make_snapshot(t)); });
    task("update", "rate", config_.rate, [this](std::int64_t t) { update(t); });
    if (config_.map_period > 0)
      task("map", "map_period", 1.0 / config_.map_period, [this](std::int64_t t) { publish_map(t); });
    if (config_.fit.enabled)
      task("fit", "fit.period_s", 1.0 / config_.fit.period_s, [this](std::int64_t t) { start_fit(t); });
  }

  ~GpProcess() override {
    if (fit_.valid()) fit_.wait();
  }

 private:
  void update(std::int64_t t) {
    maybe_apply_fit(t);
    const double ts = utime_to_seconds(t);
    for (const auto& s : sequencer_.take(ts)) {
      if (frozen_.frozen(s)) {  // a stuck sensor: the same value again from elsewhere
        warn("sample " + std::to_string(s.seq) + ": rejected_frozen (value " + std::to_string(s.value) +
             " repeated " + std::to_string(floe::runtime::FrozenSampleCheck::kRepeats) + " or more times in a row; " +
             std::to_string(frozen_.refused()) + " refused so far)");
        continue;
      }
      const auto result = publisher_->add(static_cast<std::uint64_t>(s.seq),
                                          Eigen::Vector3d(s.position[0], s.position[1], s.position[2]), s.value);
      if (result != floe::gp::AddResult::Added && result != floe::gp::AddResult::Merged)
        warn("sample " + std::to_string(s.seq) + ": " + floe::gp::to_string(result));
    }
    if (const auto missing = sequencer_.request(ts)) {
      // A gap in the sequence (a lost sample, or a restart: everything before the first one seen).
      floe_msgs::chla_request_t m{};
      m.utime = t;
      m.requester = name();
      m.from_seq = missing->first;
      m.to_seq = missing->second;
      chla_request_out_.publish(m);
      warn("samples " + std::to_string(missing->first) + " to " + std::to_string(missing->second - 1) +
           " missing: asked floe-sim for them again");
    }
    if (publisher_->snapshot_due() || snapshot_requested_) {  // a replica that missed a message asked for one
      snapshot_requested_ = false;
      gp_model_out_.publish(publisher_->make_snapshot(t));
    } else if (publisher_->has_pending_delta())
      gp_model_out_.publish(publisher_->make_delta(t));
  }

  void publish_map(std::int64_t t) {
    const auto& f = config_.options.filter;
    Eigen::Vector3d lo = f.box_min, hi = f.box_max;
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(lo[i]) || !std::isfinite(hi[i])) {  // no filter box: the paper's mission box
        lo[i] = 0.0;
        hi[i] = i < 2 ? 300.0 : 30.0;
      }
    const Eigen::Vector3i counts(static_cast<int>(config_.map_grid[0]), static_cast<int>(config_.map_grid[1]),
                                 static_cast<int>(config_.map_grid[2]));
    const auto grid = floe::gp::predict_grid(publisher_->model(), lo, hi, counts);
    floe_msgs::gp_map_t m{};
    m.utime = t;
    m.version = static_cast<std::int64_t>(publisher_->model().version());
    for (int i = 0; i < 3; ++i) {
      m.origin[i] = lo[i];
      m.spacing[i] = counts[i] > 1 ? (hi[i] - lo[i]) / (counts[i] - 1) : 0.0;
    }
    m.nx = counts[0];
    m.ny = counts[1];
    m.nz = counts[2];
    m.num_points = static_cast<std::int32_t>(grid.mean.size());
    m.mean.assign(grid.mean.begin(), grid.mean.end());
    m.variance.assign(grid.variance.begin(), grid.variance.end());
    gp_map_out_.publish(m);
  }

  void start_fit(std::int64_t t) {
    if (fit_.valid() || publisher_->model().size() < 10) return;  // one at a time; too few samples to learn from
    const floe::gp::GaussianProcess copy = publisher_->model();   // copy-on-write: updates go on meanwhile
    const floe::gp::FitOptions options = config_.fit;
    fit_ = std::async(std::launch::async, [copy, options] { return floe::gp::fit_hyperparameters(copy, options); });
    fit_apply_at_ = t + seconds_to_utime(config_.fit_apply_delay);
  }

  void maybe_apply_fit(std::int64_t t) {
    if (!fit_.valid() || t < fit_apply_at_) return;
    if (!lockstep() && fit_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
    const floe::gp::FitResult result = fit_.get();  // lockstep: waits, so the mission time of the change is fixed
    if (!result.success) {
      warn("hyperparameter fit failed; keeping the current values");
      return;
    }
    publisher_->set_hyperparameters(result.hyper);
    publish_event(floe_msgs::mission_event_t::INFO, floe_msgs::mission_event_t::SEV_INFO,
                  "gp: new hyperparameters sigma " + std::to_string(result.hyper.signal_std) + ", l [" +
                      std::to_string(result.hyper.lengthscales[0]) + ", " + std::to_string(result.hyper.lengthscales[1]) +
                      ", " + std::to_string(result.hyper.lengthscales[2]) + "], log-likelihood " +
                      std::to_string(result.log_marginal_likelihood),
                  result.log_marginal_likelihood);
  }

  floe::gp::GpConfig config_;
  std::unique_ptr<floe::runtime::GpPublisher> publisher_;
  floe::runtime::SampleSequencer sequencer_;  // samples added in sequence order, gaps asked for again
  floe::runtime::FrozenSampleCheck frozen_;   // a stuck Chla sensor's repeated values are refused
  std::future<floe::gp::FitResult> fit_;
  std::int64_t fit_apply_at_ = 0;
  floe::runtime::Publisher<floe_msgs::gp_model_t> gp_model_out_;
  floe::runtime::Publisher<floe_msgs::gp_map_t> gp_map_out_;
  floe::runtime::Publisher<floe_msgs::chla_request_t> chla_request_out_;
  bool snapshot_requested_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<GpProcess>(
      argc, argv, "floe-gp", "GP spatial model of the Chla field, learned online; distributes the model to the planners.");
}
