// floe-fixture: the runtime's own test process. Runs configured periodic
// tasks that publish demo_payload_t on "DEMO.<name>.<task>", optionally mixing
// in what it hears on other channels (to show data flow is deterministic),
// optionally burning CPU per run or crashing at a mission time (to exercise
// on_exit). Any fixture can be the lockstep time master.
//
//   fixture_a:
//     tasks: [{name: fast, rate: 50}, {name: slow, rate: 0.5}]
//     listen: [DEMO.fixture_b.fast]
//     work_us: 0          # busy wall time per task run (us)
//     fail_at: -1         # mission time (s) at which to crash (exit fail_code, no goodbye); < 0: never
//     fail_code: 3
//     fail_on_restart: false   # crash again after a restart?
#include <floe_msgs/demo_payload_t.hpp>

#include <chrono>
#include <cstdlib>
#include <map>

#include "floe/runtime/process.hpp"

namespace {

using floe::runtime::Process;
using floe::runtime::ProcessContext;

class FixtureProcess : public Process {
 public:
  explicit FixtureProcess(const ProcessContext& ctx) : Process(ctx) {
    auto r = section();
    r.optional("work_us", work_us_, floe::core::in_range(0, 1e7));
    r.optional("fail_at", fail_at_s_, floe::core::Check<double>{});
    r.optional("fail_code", fail_code_, floe::core::int_in_range(1, 255));
    r.optional("fail_on_restart", fail_on_restart_);
    std::vector<std::string> listen;
    r.optional("listen", listen);
    const char* restarts = std::getenv("FLOE_RESTARTS");
    restarted_ = restarts && std::string(restarts) != "0";
    r.sequence("tasks", [&](floe::core::ConfigReader& t, std::size_t) {
      std::string task;
      t.required("name", task, floe::core::non_empty());
      const std::string channel = "DEMO." + name() + "." + task;
      auto rng = std::make_shared<floe::core::Rng>(seed(task));
      auto count = std::make_shared<std::int64_t>(0);
      const auto out = publishes(floe::runtime::Channel<floe_msgs::demo_payload_t>{channel.c_str()});
      double rate = 1.0;  // Hz
      t.optional("rate", rate, floe::core::positive());
      add_task(task, rate, floe::runtime::period_for_rate(t, "rate", rate, run_config().clock),
               [this, out, task, rng, count](std::int64_t utime) {
        maybe_fail(utime);
        burn();
        floe_msgs::demo_payload_t m{};
        m.utime = utime;
        m.source = name();
        m.task = task;
        m.count = ++*count;
        m.value = rng->uniform();
        for (const auto& [c, v] : heard_) m.value += 1e-3 * v;
        out.publish(m);
      });
    });
    for (const auto& c : listen)
      subscribe(floe::runtime::Channel<floe_msgs::demo_payload_t>{c.c_str()},
                [this, c](const floe_msgs::demo_payload_t& m) { heard_[c] = m.value; });
    r.finish();
  }

 private:
  void maybe_fail(std::int64_t utime) {
    if (fail_at_s_ < 0 || (restarted_ && !fail_on_restart_)) return;
    if (static_cast<double>(utime) * 1e-6 >= fail_at_s_) std::_Exit(fail_code_);
  }
  void burn() const {
    if (work_us_ <= 0) return;
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<long>(work_us_));
    while (std::chrono::steady_clock::now() < until) {
    }
  }

  double work_us_ = 0;
  double fail_at_s_ = -1;
  int fail_code_ = 3;
  bool fail_on_restart_ = false;
  bool restarted_ = false;
  std::map<std::string, double> heard_;
};

}  // namespace

int main(int argc, char** argv) {
  return floe::runtime::process_main<FixtureProcess>(argc, argv, "floe-fixture",
                                                     "Runtime test fixture: periodic demo publishers.");
}
