// Several Process objects on one memq:// bus, stepped like the lockstep
// master steps them: a message stamped t reaches tasks at times > t only, so
// the order in which processes run within a tick does not change any result.
#include <gtest/gtest.h>

#include <floe_msgs/demo_payload_t.hpp>

#include <lcm/lcm-cpp.hpp>

#include "floe/runtime/process.hpp"

namespace {

using floe::runtime::Process;
constexpr floe::runtime::Channel<floe_msgs::demo_payload_t> kDemo{"DEMO.producer"};
using floe::runtime::ProcessContext;

const char* kConfig = R"(
clock: {tick: 0.05, end_time: 2, master: producer}
processes: {producer: {exec: x}, consumer: {exec: x}}
producer: {rate: 20}
consumer: {rate: 10}
)";

class Producer : public Process {
 public:
  explicit Producer(const ProcessContext& ctx) : Process(ctx) {
    auto r = section();
    out_ = publishes(kDemo);
    double rate = 1.0;
    r.optional("rate", rate, floe::core::positive());
    add_task("produce", rate, floe::runtime::period_for_rate(r, "rate", rate, run_config().clock), [this](std::int64_t t) {
      floe_msgs::demo_payload_t m{};
      m.utime = t;
      m.source = name();
      m.value = static_cast<double>(t);
      out_.publish(m);
    });
    r.finish();
  }

 private:
  floe::runtime::Publisher<floe_msgs::demo_payload_t> out_;
};

class Consumer : public Process {
 public:
  explicit Consumer(const ProcessContext& ctx) : Process(ctx) {
    subscribe(kDemo, [this](const floe_msgs::demo_payload_t& m) {
      latest = m.value;
      ++received;
    });
    auto r = section();
    double rate = 1.0;
    r.optional("rate", rate, floe::core::positive());
    add_task("consume", rate, floe::runtime::period_for_rate(r, "rate", rate, run_config().clock), [this](std::int64_t t) {
      seen.emplace_back(t, latest);
    });
    r.finish();
  }
  double latest = -1;
  int received = 0;
  std::vector<std::pair<std::int64_t, double>> seen;
};

std::vector<std::pair<std::int64_t, double>> run(bool consumer_first) {
  auto doc = floe::core::ConfigDocument::from_string(kConfig, "inproc.yaml");
  auto bus = std::make_shared<lcm::LCM>("memq://");
  Producer producer(ProcessContext(doc, "producer", bus));
  Consumer consumer(ProcessContext(doc, "consumer", bus));
  for (std::int64_t t = 0; t <= 2'000'000; t += 50'000) {
    if (consumer_first) consumer.step_to(t);
    producer.step_to(t);
    if (!consumer_first) consumer.step_to(t);
    while (bus->handleTimeout(0) > 0) {  // the bus delivers into the processes' mailboxes
    }
  }
  EXPECT_EQ(consumer.received, 40);  // all but the last (stamped 2 s, still pending) were delivered
  return consumer.seen;
}

}  // namespace

TEST(InProcess, MessagesAreVisibleOnlyAfterTheirTick) {
  const auto a = run(true);
  const auto b = run(false);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 21u);
  EXPECT_EQ(a[0].second, -1);  // nothing before t = 0
  for (std::size_t i = 1; i < a.size(); ++i) {
    // At consumer time t the latest visible producer message is from t - 50 ms.
    EXPECT_EQ(a[i].second, static_cast<double>(a[i].first - 50'000)) << "at t = " << a[i].first;
  }
}
