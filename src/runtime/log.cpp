#include "floe/runtime/channels.hpp"
#include "floe/runtime/log.hpp"

#include <floe_msgs/plan_t.hpp>

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <set>
#include <stdexcept>

namespace floe::runtime {

void for_each_log_record(const std::string& path, const std::function<void(const LogRecord&)>& each) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw std::runtime_error(path + ": cannot open the LCM log");
  LogRecord r;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    r.channel = e->channel;
    r.timestamp_us = e->timestamp;
    const auto* p = static_cast<const std::uint8_t*>(e->data);
    r.data.assign(p, p + e->datalen);
    each(r);
  }
}

namespace {

using Payloads = std::map<std::string, std::vector<std::vector<std::uint8_t>>>;

Payloads collect(const std::string& path, const std::set<std::string>& ignore) {
  Payloads out;
  for_each_log_record(path, [&](const LogRecord& r) {
    if (ignore.count(r.channel)) return;
    std::vector<std::uint8_t> data = r.data;
    if (r.channel == channels::kLtpPlan.name || r.channel == channels::kStpPlan.name) {
      floe_msgs::plan_t plan;
      if (plan.decode(data.data(), 0, static_cast<int>(data.size())) >= 0) {
        plan.solve_time_s = 0.0;
        data.resize(static_cast<std::size_t>(plan.getEncodedSize()));
        plan.encode(data.data(), 0, static_cast<int>(data.size()));
      }
    }
    out[r.channel].push_back(std::move(data));
  });
  for (auto& [channel, list] : out) {
    std::sort(list.begin(), list.end());
    if (channel == channels::kTick.name || channel == channels::kTickDone.name)
      list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return out;
}

}  // namespace

LogDifference compare_logs(const std::string& a, const std::string& b, const std::vector<std::string>& ignore) {
  // Not compared: wall-clock heartbeats, the recorder's markers, and the
  // lockstep delivery's requests and resends (present only when a message
  // was lost; what they repair is compared on its own channel), and LCM's
  // own start-up self-test, which liblcm sends a varying number of times.
  std::set<std::string> skip{channels::kStatus.name,        kLoggerProbeChannel,      kLoggerEndChannel,
                             channels::kResendRequest.name, channels::kResend.name, "LCM_SELF_TEST"};
  skip.insert(ignore.begin(), ignore.end());
  const Payloads pa = collect(a, skip);
  const Payloads pb = collect(b, skip);
  LogDifference d;
  std::set<std::string> channels;
  for (const auto& [c, l] : pa) {
    channels.insert(c);
    d.counts_a[c] = l.size();
  }
  for (const auto& [c, l] : pb) {
    channels.insert(c);
    d.counts_b[c] = l.size();
  }
  for (const auto& c : channels) {
    const auto ia = pa.find(c);
    const auto ib = pb.find(c);
    const std::size_t na = ia == pa.end() ? 0 : ia->second.size();
    const std::size_t nb = ib == pb.end() ? 0 : ib->second.size();
    if (na != nb) {
      d.identical = false;
      d.differences.push_back(c + ": " + std::to_string(na) + " messages vs " + std::to_string(nb));
      continue;
    }
    std::size_t differing = 0;
    for (std::size_t i = 0; i < na; ++i)
      if (ia->second[i] != ib->second[i]) ++differing;
    if (differing) {
      d.identical = false;
      d.differences.push_back(c + ": " + std::to_string(differing) + " of " + std::to_string(na) +
                              " payloads differ");
    }
  }
  return d;
}

}  // namespace floe::runtime
