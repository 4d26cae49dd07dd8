// The GP distribution protocol: a replica that starts late or misses a delta
// holds a model bit-identical to the master's after the next snapshot.
#include <gtest/gtest.h>

#include <cstring>

#include "floe/runtime/gp_link.hpp"

namespace {

using floe::gp::GaussianProcess;
using floe::runtime::GpPublisher;
using floe::runtime::GpReplica;

floe::gp::GpOptions options() {
  floe::gp::GpOptions o;
  o.budget.max_samples = 60;  // exercise budget removals on both sides
  o.filter.value_min = -0.1;
  o.filter.value_max = 100;
  return o;
}

GaussianProcess paper_model() {
  floe::gp::PriorMean prior;
  prior.kind = floe::gp::PriorMean::Kind::Gaussian;
  return GaussianProcess(floe::gp::Hyperparameters{}, prior, options());
}

// Samples 10 m apart along a lawnmower-like path, as in the mission.
Eigen::Vector3d path(int i) { return {20.0 + 10.0 * (i % 20), 20.0 + 15.0 * (i / 20), 8.0 + 0.1 * (i % 7)}; }
double field(const Eigen::Vector3d& p) { return std::exp(-(p - Eigen::Vector3d(150, 150, 10)).squaredNorm() / 5000.0); }

bool bit_identical(const GaussianProcess& a, const GaussianProcess& b) {
  if (a.version() != b.version() || a.ids() != b.ids()) return false;
  const Eigen::MatrixXd la = a.cholesky_factor(), lb = b.cholesky_factor();
  const Eigen::VectorXd aa = a.alpha(), ab = b.alpha();
  if (la.size() != lb.size() || aa.size() != ab.size()) return false;
  if (std::memcmp(la.data(), lb.data(), sizeof(double) * la.size()) != 0) return false;
  if (std::memcmp(aa.data(), ab.data(), sizeof(double) * aa.size()) != 0) return false;
  for (int i = 0; i < 25; ++i) {
    const Eigen::Vector3d q(12.0 * i, 300.0 - 11.0 * i, 2.0 + i);
    const auto pa = a.predict(q, floe::gp::Derivatives::Gradient);
    const auto pb = b.predict(q, floe::gp::Derivatives::Gradient);
    if (std::memcmp(&pa.mean, &pb.mean, sizeof(double)) || std::memcmp(&pa.variance, &pb.variance, sizeof(double)) ||
        pa.mean_gradient != pb.mean_gradient || pa.variance_gradient != pb.variance_gradient)
      return false;
  }
  return true;
}

}  // namespace

TEST(GpLink, ReplicaFollowsDeltasAndRecoversAfterASnapshot) {
  GpPublisher master(paper_model());
  GpReplica on_time(options()), lossy(options()), late(options());
  int sample = 0;
  auto add_batch = [&](int k) {
    for (int i = 0; i < k; ++i, ++sample) {
      const Eigen::Vector3d p = path(sample);
      master.add(static_cast<std::uint64_t>(sample), p, field(p));
    }
  };
  // Start: snapshot of the empty model.
  auto snap0 = master.make_snapshot(0);
  EXPECT_TRUE(on_time.apply(snap0));
  EXPECT_TRUE(lossy.apply(snap0));
  std::uint64_t version_before_loss = 0;
  std::int64_t checksum_before_loss = 0;
  for (int round = 0; round < 40; ++round) {
    add_batch(2);
    const auto delta = master.make_delta(round * 1000);
    EXPECT_TRUE(on_time.apply(delta)) << on_time.last_problem();
    if (round == 6) {
      version_before_loss = master.model().version();
      checksum_before_loss = delta.checksum;
    }
    if (round != 7) lossy.apply(delta);  // round 7 is lost: every later delta is refused
  }
  EXPECT_TRUE(bit_identical(master.model(), on_time.model()));
  EXPECT_GT(master.model().statistics().removed_by_budget, 0u);  // the budget was exercised
  // The lossy replica keeps the master's model of round 6 (not the prior) until a snapshot.
  ASSERT_TRUE(lossy.ready());
  EXPECT_TRUE(lossy.behind());
  EXPECT_EQ(lossy.version(), version_before_loss);
  EXPECT_EQ(floe::runtime::model_checksum(lossy.model()), checksum_before_loss);
  EXPECT_GT(lossy.messages_dropped(), 0u);
  // The next snapshot heals the lossy replica and starts the late one.
  const auto snap = master.make_snapshot(50000);
  EXPECT_TRUE(lossy.apply(snap));
  EXPECT_FALSE(lossy.behind());
  EXPECT_TRUE(late.apply(snap));
  EXPECT_TRUE(on_time.apply(snap));
  add_batch(3);
  const auto delta = master.make_delta(51000);
  for (auto* r : {&on_time, &lossy, &late}) {
    EXPECT_TRUE(r->apply(delta)) << r->last_problem();
    EXPECT_TRUE(bit_identical(master.model(), r->model()));
  }
  EXPECT_EQ(snap.num_samples, 60);
}

TEST(GpLink, NewHyperparametersRequireASnapshot) {
  GpPublisher master(paper_model());
  GpReplica replica(options());
  replica.apply(master.make_snapshot(0));
  for (int i = 0; i < 10; ++i) master.add(static_cast<std::uint64_t>(i), path(i), field(path(i)));
  replica.apply(master.make_delta(1));
  floe::gp::Hyperparameters h;
  h.lengthscales = {80, 80, 5};
  master.set_hyperparameters(h);
  EXPECT_TRUE(master.snapshot_due());
  const auto snap = master.make_snapshot(2);
  EXPECT_FALSE(master.snapshot_due());
  EXPECT_TRUE(replica.apply(snap));
  EXPECT_EQ(replica.model().hyperparameters().lengthscales, h.lengthscales);
  EXPECT_TRUE(bit_identical(master.model(), replica.model()));
}

namespace {
floe_msgs::chla_sample_t sample(std::int64_t seq) {
  floe_msgs::chla_sample_t s{};
  s.utime = seq * 5000000;
  s.seq = seq;
  s.value = 0.1 * static_cast<double>(seq);
  return s;
}
std::vector<std::int64_t> seqs(const std::vector<floe_msgs::chla_sample_t>& v) {
  std::vector<std::int64_t> out;
  for (const auto& s : v) out.push_back(s.seq);
  return out;
}
}  // namespace

TEST(SampleSequencer, HandsOutSamplesInOrderAndAsksForAGapAtOnce) {
  floe::runtime::SampleSequencer q(2.0, 30.0);
  q.offer(sample(0), 0.0);
  q.offer(sample(1), 5.0);
  EXPECT_EQ(seqs(q.take(5.0)), (std::vector<std::int64_t>{0, 1}));
  EXPECT_FALSE(q.request(5.0));
  q.offer(sample(3), 15.0);  // 2 was lost
  EXPECT_TRUE(q.take(15.0).empty()) << "3 waits for 2";
  const auto r = q.request(15.0);
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, (std::pair<std::int64_t, std::int64_t>{2, 3}));
  EXPECT_FALSE(q.request(16.0)) << "asked less than retry_s ago";
  EXPECT_TRUE(q.request(17.5)) << "asked again";
  q.offer(sample(2), 18.0);
  q.offer(sample(3), 18.0);  // sent again as well
  EXPECT_EQ(seqs(q.take(18.0)), (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(q.duplicates(), 1);
  EXPECT_EQ(q.lost(), 0);
}

TEST(SampleSequencer, ARestartAsksForEverythingBeforeItsFirstSample) {
  floe::runtime::SampleSequencer q;
  q.offer(sample(20), 100.0);
  const auto r = q.request(100.0);
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, (std::pair<std::int64_t, std::int64_t>{0, 20}));
  for (std::int64_t k = 0; k < 20; ++k) q.offer(sample(k), 101.0);
  const auto all = q.take(101.0);
  ASSERT_EQ(all.size(), 21u);
  for (std::int64_t k = 0; k <= 20; ++k) EXPECT_EQ(all[static_cast<std::size_t>(k)].seq, k);
}

TEST(SampleSequencer, SkipsAGapThatStaysOpenTooLong) {
  floe::runtime::SampleSequencer q(2.0, 30.0);
  q.offer(sample(0), 0.0);
  q.take(0.0);
  q.offer(sample(2), 10.0);
  EXPECT_TRUE(q.take(39.0).empty());
  EXPECT_EQ(seqs(q.take(40.5)), (std::vector<std::int64_t>{2}));
  EXPECT_EQ(q.lost(), 1);
  EXPECT_EQ(q.next_seq(), 3);
}

// floe-sim's CHLA_INDEX: a lost last sample (no later one to reveal the gap)
// is asked for as soon as the count is announced; a count already seen, or
// one behind the samples, asks for nothing; a tail that never comes is
// skipped after give_up_s like any gap.
TEST(SampleSequencer, TheAnnouncedCountRevealsALostLastSample) {
  floe::runtime::SampleSequencer q(2.0, 30.0);
  q.offer(sample(0), 0.0);
  q.offer(sample(1), 5.0);
  EXPECT_EQ(seqs(q.take(5.0)), (std::vector<std::int64_t>{0, 1}));
  q.announce(2, 6.0);
  EXPECT_FALSE(q.request(6.0));
  q.announce(1, 6.5);  // an old announcement
  EXPECT_FALSE(q.request(6.5));
  q.announce(3, 11.0);  // sample 2 was taken and lost
  EXPECT_TRUE(q.take(11.0).empty());
  const auto r = q.request(11.0);
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, (std::pair<std::int64_t, std::int64_t>{2, 3}));
  q.offer(sample(2), 11.5);
  EXPECT_EQ(seqs(q.take(11.5)), (std::vector<std::int64_t>{2}));
  EXPECT_FALSE(q.request(14.0));
  q.announce(5, 30.0);  // 3 and 4 never come
  EXPECT_TRUE(q.take(59.0).empty());
  EXPECT_TRUE(q.take(60.5).empty());
  EXPECT_EQ(q.lost(), 2);
  EXPECT_EQ(q.next_seq(), 5);
  EXPECT_FALSE(q.request(61.0));
}

// A restarted floe-gp asks for every sample at floe-sim's first announcement,
// before its next sample arrives.
TEST(SampleSequencer, ARestartAsksForEverythingAtTheFirstAnnouncement) {
  floe::runtime::SampleSequencer q;
  q.announce(20, 100.0);
  const auto r = q.request(100.0);
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, (std::pair<std::int64_t, std::int64_t>{0, 20}));
}

// A frozen Chla sensor repeats its value exactly from new places: from the
// third such sample on they are refused, until the value changes; a value
// repeated without moving (the vehicle at rest) is not a sign of a stuck sensor.
TEST(FrozenSampleCheck, RefusesTheThirdIdenticalValueFromAnotherPlace) {
  floe::runtime::FrozenSampleCheck check;
  const auto at = [](std::int64_t seq, double x, double value) {
    floe_msgs::chla_sample_t s = sample(seq);
    s.position[0] = x;
    s.value = value;
    return s;
  };
  EXPECT_FALSE(check.frozen(at(0, 0.0, 0.51)));
  EXPECT_FALSE(check.frozen(at(1, 10.0, 0.52)));
  EXPECT_FALSE(check.frozen(at(2, 20.0, 0.52)));  // twice: could be chance
  EXPECT_TRUE(check.frozen(at(3, 30.0, 0.52)));
  EXPECT_TRUE(check.frozen(at(4, 40.0, 0.52)));
  EXPECT_FALSE(check.frozen(at(5, 50.0, 0.61)));  // the sensor is back
  EXPECT_EQ(check.refused(), 2);
  // At rest: the same value from the same place is kept.
  floe::runtime::FrozenSampleCheck still;
  for (std::int64_t k = 0; k < 5; ++k) EXPECT_FALSE(still.frozen(at(k, 5.0 + 0.1 * static_cast<double>(k), 0.7)));
  // NaN is the GP's to refuse, and does not start a run.
  floe::runtime::FrozenSampleCheck nan;
  for (std::int64_t k = 0; k < 4; ++k) EXPECT_FALSE(nan.frozen(at(k, 10.0 * static_cast<double>(k), std::nan(""))));
}
