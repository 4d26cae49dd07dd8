// Reading LCM log files (run.lcmlog) and comparing two runs.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace floe::runtime {

struct LogRecord {
  std::string channel;
  std::int64_t timestamp_us;  // wall time of reception (lcm-logger's stamp)
  std::vector<std::uint8_t> data;
};

// Calls `each` for every record in order; throws std::runtime_error when the
// file cannot be opened.
void for_each_log_record(const std::string& path, const std::function<void(const LogRecord&)>& each);

// Decodes a record as an LCM type; false on a type mismatch.
template <class Msg>
bool decode_record(const LogRecord& r, Msg& out) {
  return out.decode(r.data.data(), 0, static_cast<int>(r.data.size())) >= 0;
}

// Payload comparison for determinism checks. Per channel, the multiset of
// payloads (sorted bytes; every floe message starts with utime, so this is
// mission-time order) must be equal. Channels carrying wall-clock
// measurements are masked:
//   FLOE_STATUS         ignored (wall time, task durations)
//   FLOE_LOGGER_PROBE   ignored (the launcher's probe)
//   FLOE_LOGGER_END     ignored (the launcher's end-of-recording marker)
//   FLOE_RESEND_REQUEST, FLOE_RESEND  ignored (lockstep repairs of lost messages)
//   LCM_SELF_TEST       ignored (liblcm's start-up self-test, sent a varying number of times)
//   FLOE_TICK, FLOE_TICK_DONE  compared as sets (re-requests duplicate them)
//   LTP_PLAN, STP_PLAN  plan_t.solve_time_s zeroed
struct LogDifference {
  bool identical = true;
  std::map<std::string, std::size_t> counts_a, counts_b;  // compared messages per channel
  std::vector<std::string> differences;                  // one line each
};
LogDifference compare_logs(const std::string& a, const std::string& b, const std::vector<std::string>& ignore = {});

}  // namespace floe::runtime
