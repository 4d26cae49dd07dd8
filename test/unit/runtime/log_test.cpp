// compare_logs (floe log diff): payloads compared per channel, the channels
// that carry wall-clock or transport artefacts left out.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "floe/runtime/log.hpp"

namespace {

// An LCM log with the given (channel, payload) events, in a fresh temporary file.
std::string write_log(const std::string& name, const std::vector<std::pair<std::string, std::string>>& events) {
  const std::string path = (std::filesystem::temp_directory_path() / ("floe_log_test_" + name + ".lcmlog")).string();
  std::remove(path.c_str());
  lcm::LogFile log(path, "w");
  EXPECT_TRUE(log.good());
  std::int64_t t = 0;
  for (const auto& [channel, payload] : events) {
    lcm::LogEvent e{};
    e.timestamp = t += 1000;
    e.channel = channel;
    e.datalen = static_cast<int32_t>(payload.size());
    e.data = const_cast<char*>(payload.data());
    EXPECT_EQ(log.writeEvent(&e), 0);
  }
  return path;
}

}  // namespace

TEST(CompareLogs, IgnoresLcmSelfTestAndHeartbeatsButNotData) {
  const std::string a = write_log("a", {{"LCM_SELF_TEST", "lcm self test"}, {"CHLA_SAMPLE", "one"}, {"FLOE_STATUS", "x"}});
  const std::string b = write_log("b", {{"LCM_SELF_TEST", "lcm self test"},
                                        {"LCM_SELF_TEST", "lcm self test"},
                                        {"CHLA_SAMPLE", "one"},
                                        {"FLOE_STATUS", "y"}});
  EXPECT_TRUE(floe::runtime::compare_logs(a, b).identical);
  const std::string c = write_log("c", {{"CHLA_SAMPLE", "two"}});
  const auto d = floe::runtime::compare_logs(a, c);
  EXPECT_FALSE(d.identical);
  ASSERT_EQ(d.differences.size(), 1u);
  EXPECT_NE(d.differences[0].find("CHLA_SAMPLE"), std::string::npos) << d.differences[0];
  for (const auto& p : {a, b, c}) std::remove(p.c_str());
}
