#include "floe/runtime/gp_link.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace floe::runtime {

using floe::gp::GaussianProcess;

std::int64_t model_checksum(const floe::gp::GaussianProcess& gp) { return static_cast<std::int64_t>(gp.state_hash()); }

floe::gp::Hyperparameters hyperparameters_of(const floe_msgs::gp_model_t& m) {
  floe::gp::Hyperparameters h;
  h.signal_std = m.signal_std;
  h.lengthscales = Eigen::Vector3d(m.lengthscales[0], m.lengthscales[1], m.lengthscales[2]);
  h.noise_std = m.noise_std;
  return h;
}

floe::gp::PriorMean prior_of(const floe_msgs::gp_model_t& m) {
  floe::gp::PriorMean p;
  p.kind = m.prior_kind == 1 ? floe::gp::PriorMean::Kind::Gaussian : floe::gp::PriorMean::Kind::Constant;
  p.value = m.prior_value;
  p.amplitude = m.prior_amplitude;
  p.center = Eigen::Vector3d(m.prior_center[0], m.prior_center[1], m.prior_center[2]);
  p.lengthscales = Eigen::Vector3d(m.prior_lengthscales[0], m.prior_lengthscales[1], m.prior_lengthscales[2]);
  return p;
}

floe::gp::AddResult GpPublisher::add(std::uint64_t id, const Eigen::Vector3d& position, double value) {
  const std::vector<std::uint64_t> before = model_.ids();
  const auto result = model_.add(id, position, value);
  pending_.push_back(Op{id, position, value});
  // Which samples left the model (budget removals) - for the replica's check.
  const std::vector<std::uint64_t> after = model_.ids();
  const std::set<std::uint64_t> now(after.begin(), after.end());
  for (const auto i : before)
    if (!now.count(i)) removed_.push_back(i);
  return result;
}

void GpPublisher::set_hyperparameters(const floe::gp::Hyperparameters& hyper) {
  model_.set_hyperparameters(hyper);
  snapshot_required_ = true;
}

void GpPublisher::fill_header(floe_msgs::gp_model_t& m, std::int64_t utime) const {
  const auto& h = model_.hyperparameters();
  const auto& p = model_.prior_mean();
  m.utime = utime;
  m.version = static_cast<std::int64_t>(model_.version());
  m.signal_std = h.signal_std;
  for (int i = 0; i < 3; ++i) {
    m.lengthscales[i] = h.lengthscales[i];
    m.prior_center[i] = p.center[i];
    m.prior_lengthscales[i] = p.lengthscales[i];
  }
  m.noise_std = h.noise_std;
  m.jitter = model_.statistics().jitter;
  m.prior_kind = p.kind == floe::gp::PriorMean::Kind::Gaussian ? 1 : 0;
  m.prior_value = p.value;
  m.prior_amplitude = p.amplitude;
  m.total_samples = static_cast<std::int32_t>(model_.size());
  m.checksum = model_checksum(model_);
}

floe_msgs::gp_model_t GpPublisher::make_delta(std::int64_t utime) {
  floe_msgs::gp_model_t m{};
  fill_header(m, utime);
  m.kind = floe_msgs::gp_model_t::DELTA;
  m.base_version = static_cast<std::int64_t>(published_version_);
  m.num_removed = static_cast<std::int32_t>(removed_.size());
  for (const auto id : removed_) m.removed_ids.push_back(static_cast<std::int64_t>(id));
  m.num_samples = static_cast<std::int32_t>(pending_.size());
  for (const auto& op : pending_) {
    m.sample_ids.push_back(static_cast<std::int64_t>(op.id));
    m.positions.push_back({op.position.x(), op.position.y(), op.position.z()});
    m.values.push_back(op.value);
    m.counts.push_back(1);
  }
  pending_.clear();
  removed_.clear();
  published_version_ = model_.version();
  return m;
}

floe_msgs::gp_model_t GpPublisher::make_snapshot(std::int64_t utime) {
  model_.rebuild();
  floe_msgs::gp_model_t m{};
  fill_header(m, utime);
  m.kind = floe_msgs::gp_model_t::SNAPSHOT;
  m.base_version = m.version;
  m.num_removed = 0;
  const auto samples = model_.samples();
  m.num_samples = static_cast<std::int32_t>(samples.size());
  for (const auto& s : samples) {
    m.sample_ids.push_back(static_cast<std::int64_t>(s.id));
    m.positions.push_back({s.position.x(), s.position.y(), s.position.z()});
    m.values.push_back(s.value);
    m.counts.push_back(static_cast<std::int32_t>(s.count));
  }
  pending_.clear();
  removed_.clear();
  published_version_ = model_.version();
  snapshot_required_ = false;
  return m;
}

bool GpReplica::apply(const floe_msgs::gp_model_t& m) {
  if (m.kind == floe_msgs::gp_model_t::SNAPSHOT) {
    std::vector<floe::gp::Sample> samples(static_cast<std::size_t>(m.num_samples));
    for (std::size_t i = 0; i < samples.size(); ++i) {
      samples[i].id = static_cast<std::uint64_t>(m.sample_ids[i]);
      samples[i].position = Eigen::Vector3d(m.positions[i][0], m.positions[i][1], m.positions[i][2]);
      samples[i].value = m.values[i];
      samples[i].count = static_cast<std::uint32_t>(std::max(1, m.counts[i]));
    }
    model_ = GaussianProcess::from_snapshot(hyperparameters_of(m), prior_of(m), options_, samples,
                                            static_cast<std::uint64_t>(m.version));
    if (m.checksum != 0 && model_checksum(*model_) != m.checksum) {
      ++dropped_;
      problem_ = "snapshot rebuilt to a different model than the master's (another binary or CPU?)";
      model_.reset();
      return false;
    }
    ++snapshots_;
    behind_ = false;
    problem_.clear();
    return true;
  }
  if (!model_) {
    ++dropped_;
    problem_ = "delta before any snapshot";
    return false;
  }
  if (static_cast<std::int64_t>(model_->version()) != m.base_version) {
    // A message was missed: the model stays as it is, an earlier model of the
    // master's (better to plan on than the prior), until a snapshot comes.
    ++dropped_;
    problem_ = "delta on version " + std::to_string(m.base_version) + ", replica at " +
               std::to_string(model_->version()) + " (a message was missed)";
    behind_ = true;
    return false;
  }
  // Replay the adds, noting budget removals exactly as the master did.
  std::vector<std::int64_t> removed;
  for (std::size_t i = 0; i < static_cast<std::size_t>(m.num_samples); ++i) {
    const std::vector<std::uint64_t> before = model_->ids();
    model_->add(static_cast<std::uint64_t>(m.sample_ids[i]),
                Eigen::Vector3d(m.positions[i][0], m.positions[i][1], m.positions[i][2]), m.values[i]);
    const std::vector<std::uint64_t> after = model_->ids();
    const std::set<std::uint64_t> now(after.begin(), after.end());
    for (const auto id : before)
      if (!now.count(id)) removed.push_back(static_cast<std::int64_t>(id));
  }
  if (static_cast<std::int64_t>(model_->version()) != m.version ||
      static_cast<std::int32_t>(model_->size()) != m.total_samples || removed != m.removed_ids ||
      (m.checksum != 0 && model_checksum(*model_) != m.checksum)) {
    ++dropped_;
    problem_ = "delta replay diverged from the master (different gp options?)";
    model_.reset();
    return false;
  }
  ++deltas_;
  problem_.clear();
  return true;
}


void SampleSequencer::offer(const floe_msgs::chla_sample_t& sample, double t) {
  if (sample.seq < next_ || held_.count(sample.seq)) {
    ++duplicates_;
    return;
  }
  held_.emplace(sample.seq, sample);
  known_ = std::max(known_, sample.seq + 1);
  if (gap_since_ < 0 && gap_end() > next_) gap_since_ = t;
}

void SampleSequencer::announce(std::int64_t count, double t) {
  known_ = std::max(known_, count);
  if (gap_since_ < 0 && gap_end() > next_) gap_since_ = t;
}

std::int64_t SampleSequencer::gap_end() const { return held_.empty() ? known_ : held_.begin()->first; }

std::vector<floe_msgs::chla_sample_t> SampleSequencer::take(double t) {
  std::vector<floe_msgs::chla_sample_t> out;
  while (true) {
    while (!held_.empty() && held_.begin()->first == next_) {
      out.push_back(held_.begin()->second);
      held_.erase(held_.begin());
      ++next_;
    }
    const std::int64_t end = gap_end();
    if (end <= next_) {
      gap_since_ = -1.0;
      break;
    }
    if (gap_since_ < 0) gap_since_ = t;
    if (t - gap_since_ < give_up_s_) break;
    lost_ += end - next_;  // the gap stays open too long: skip it
    next_ = end;
    gap_since_ = -1.0;
  }
  return out;
}

std::optional<std::pair<std::int64_t, std::int64_t>> SampleSequencer::request(double t) {
  const std::int64_t end = gap_end();
  if (end <= next_) return std::nullopt;
  if (t - last_request_ < retry_s_) return std::nullopt;
  last_request_ = t;
  ++requests_;
  return std::make_pair(next_, end);
}

bool FrozenSampleCheck::frozen(const floe_msgs::chla_sample_t& sample) {
  if (!std::isfinite(sample.value)) return false;
  if (!have_ || sample.value != value_) {
    have_ = true;
    value_ = sample.value;
    first_ = Eigen::Vector3d(sample.position[0], sample.position[1], sample.position[2]);
    run_ = 1;
    return false;
  }
  ++run_;
  const double moved = (Eigen::Vector3d(sample.position[0], sample.position[1], sample.position[2]) - first_).norm();
  if (run_ < kRepeats || moved < kMinMove) return false;
  ++refused_;
  return true;
}

}  // namespace floe::runtime
