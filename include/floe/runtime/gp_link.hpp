// Distribution of the GP model from floe-gp (master) to the planners
// (replicas) over GP_MODEL (gp_model_t).
//
// The master's model state is a pure function of its ordered log of
// operations (floe/gp/gaussian_process.hpp). The master publishes
//   - a DELTA after every batch of new samples: the ADD operations it
//     performed, in order, with base_version (its version before) and
//     version (after);
//   - a SNAPSHOT every snapshot_period and after every hyperparameter change:
//     it first rebuilds canonically, then sends the ordered sample list.
// A replica builds its model from a snapshot (GaussianProcess::from_snapshot,
// the same canonical rebuild) and applies a delta only when its version
// equals base_version, replaying the adds with the SAME gp options (filter,
// numerics, budget) so merges, skips and budget removals happen identically;
// it then checks version, sample count and removed ids. Anything else (a
// missed delta, a late start, a restart) leaves it waiting for the next
// snapshot: within one snapshot period it holds a model bit-identical to the
// master's (same binary and CPU).
// Sizes: snapshot 44 n + ~150 bytes (n <= budget.max_samples), delta 44 bytes
// per add + 8 per removal.
#pragma once
#include <utility>
#include <map>
#include <floe_msgs/chla_sample_t.hpp>

#include <floe_msgs/gp_model_t.hpp>

#include <optional>
#include <string>
#include <vector>

#include "floe/gp/config.hpp"
#include "floe/gp/gaussian_process.hpp"

namespace floe::runtime {

// Master side.
class GpPublisher {
 public:
  explicit GpPublisher(floe::gp::GaussianProcess model) : model_(std::move(model)) {}

  const floe::gp::GaussianProcess& model() const { return model_; }
  // Adds one sample (recorded for the next delta); returns what the model did.
  floe::gp::AddResult add(std::uint64_t id, const Eigen::Vector3d& position, double value);
  // New hyperparameters (canonical rebuild); the next message must be a snapshot.
  void set_hyperparameters(const floe::gp::Hyperparameters& hyper);
  bool has_pending_delta() const { return !pending_.empty(); }
  bool snapshot_due() const { return snapshot_required_; }
  floe_msgs::gp_model_t make_delta(std::int64_t utime);
  floe_msgs::gp_model_t make_snapshot(std::int64_t utime);  // rebuilds first

 private:
  struct Op {
    std::uint64_t id;
    Eigen::Vector3d position;
    double value;
  };
  void fill_header(floe_msgs::gp_model_t& m, std::int64_t utime) const;

  floe::gp::GaussianProcess model_;
  std::vector<Op> pending_;
  std::vector<std::uint64_t> removed_;
  std::uint64_t published_version_ = 0;
  bool snapshot_required_ = true;
};

// Replica side.
class GpReplica {
 public:
  explicit GpReplica(floe::gp::GpOptions options) : options_(std::move(options)) {}

  // Applies a message; returns false when it could not (and says why in
  // last_problem()); the replica then waits for a snapshot. After a missed
  // delta it keeps its model (the master's model of an earlier version,
  // behind() true) until that snapshot; after a delta that does not replay
  // to the master's model it has none (ready() false).
  bool apply(const floe_msgs::gp_model_t& m);
  bool ready() const { return model_.has_value(); }
  bool behind() const { return behind_; }
  const floe::gp::GaussianProcess& model() const { return *model_; }
  std::uint64_t version() const { return model_ ? model_->version() : 0; }
  const std::string& last_problem() const { return problem_; }
  std::size_t snapshots_applied() const { return snapshots_; }
  std::size_t deltas_applied() const { return deltas_; }
  std::size_t messages_dropped() const { return dropped_; }

 private:
  floe::gp::GpOptions options_;
  std::optional<floe::gp::GaussianProcess> model_;
  std::string problem_;
  bool behind_ = false;
  std::size_t snapshots_ = 0, deltas_ = 0, dropped_ = 0;
};

// GaussianProcess::state_hash (FNV-1a over samples, factor, alpha): equal for bit-identical models.
std::int64_t model_checksum(const floe::gp::GaussianProcess& gp);

floe::gp::Hyperparameters hyperparameters_of(const floe_msgs::gp_model_t& m);
floe::gp::PriorMean prior_of(const floe_msgs::gp_model_t& m);


// Chla samples in sequence order (floe-gp): hands out the contiguous run from
// the next expected sequence number, holds later samples while a gap is open,
// and names the range to ask floe-sim for again (CHLA_REQUEST) - at once, then
// every retry_s while it stays open (0.5 s: a request or its answer can be
// lost too, and a few small messages a second recover a gap within seconds
// even at 30 % loss). A gap still open after give_up_s is
// skipped (its samples are counted lost), so one lost sample never blocks the
// model. A restarted floe-gp starts at 0: its first sample opens the gap of
// everything before it, which floe-sim sends again, so the model is rebuilt
// from the same ordered samples. Duplicates (samples sent again) are dropped.
// floe-sim's CHLA_INDEX (announce: how many samples it has taken) opens the
// gap of samples nobody has seen yet - a lost last sample, or a restart
// before the next sample - without waiting for a later sample.
class SampleSequencer {
 public:
  SampleSequencer(double retry_s = 0.5, double give_up_s = 30.0) : retry_s_(retry_s), give_up_s_(give_up_s) {}
  // A received sample (seq >= 0), at mission time t (s).
  void offer(const floe_msgs::chla_sample_t& sample, double t);
  // The producer has taken `count` samples (seq 0 .. count-1), at mission time t (s).
  void announce(std::int64_t count, double t);
  // The samples that are next in sequence, in order.
  std::vector<floe_msgs::chla_sample_t> take(double t);
  // The range [from, to) to request now, if any.
  std::optional<std::pair<std::int64_t, std::int64_t>> request(double t);
  std::int64_t next_seq() const { return next_; }
  std::int64_t duplicates() const { return duplicates_; }
  std::int64_t lost() const { return lost_; }
  std::int64_t requests() const { return requests_; }

 private:
  double retry_s_, give_up_s_;
  // The end of the gap after next_: the first held sample, or the announced count.
  std::int64_t gap_end() const;

  std::map<std::int64_t, floe_msgs::chla_sample_t> held_;  // seq >= next_
  std::int64_t next_ = 0;
  std::int64_t known_ = 0;      // samples known to exist: max(announced count, newest seq + 1)
  double gap_since_ = -1.0;     // mission s when the current gap was first seen
  double last_request_ = -1e18;
  std::int64_t duplicates_ = 0, lost_ = 0, requests_ = 0;
};

// A stuck Chla sensor (floe-gp, before a sample reaches the model): a sensor
// with any noise never reports the same value exactly from different places,
// a frozen one does. A sample is refused as frozen when its value is
// bit-identical to the values of the kRepeats - 1 samples before it in
// sequence order while the vehicle has moved at least kMinMove metres from
// the first of them; the first kRepeats - 1 samples of such a run are kept
// (they are indistinguishable from good ones), the rest refused until the
// value changes. Non-finite values never count (the GP refuses them itself).
class FrozenSampleCheck {
 public:
  static constexpr int kRepeats = 3;
  static constexpr double kMinMove = 1.0;  // m
  // True: refuse the sample (its value repeats a frozen run).
  bool frozen(const floe_msgs::chla_sample_t& sample);
  std::int64_t refused() const { return refused_; }

 private:
  bool have_ = false;
  double value_ = 0.0;
  Eigen::Vector3d first_ = Eigen::Vector3d::Zero();  // where the run of this value began (NED m)
  int run_ = 0;                        // samples with this value in a row
  std::int64_t refused_ = 0;
};

}  // namespace floe::runtime
