#include <gtest/gtest.h>

#include "floe/core/config.hpp"

using floe::core::Check;
using floe::core::ConfigDocument;
using floe::core::ConfigError;
using floe::core::ConfigReader;

namespace {

struct Pid {
  double kp = 1.0;
  double ki = 0.0;
  int window = 3;
  std::string mode = "fast";
};

void load(ConfigReader r, Pid& p) {
  r.required("kp", p.kp, floe::core::positive());
  r.optional("ki", p.ki, floe::core::nonnegative());
  r.optional("window", p.window, floe::core::int_at_least(1));
  r.optional("mode", p.mode, floe::core::one_of({"fast", "slow"}));
  r.finish();
}

std::string error_of(const std::string& yaml) {
  auto doc = ConfigDocument::from_string(yaml, "run.yaml");
  Pid p;
  try {
    load(doc.section("pid"), p);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, LoadsValuesAndKeepsDefaults) {
  auto doc = ConfigDocument::from_string("pid: {kp: 2.5, mode: slow}", "run.yaml");
  Pid p;
  load(doc.section("pid"), p);
  EXPECT_DOUBLE_EQ(p.kp, 2.5);
  EXPECT_DOUBLE_EQ(p.ki, 0.0);
  EXPECT_EQ(p.window, 3);
  EXPECT_EQ(p.mode, "slow");
}

TEST(Config, UnknownKeyNamesTheFullPath) {
  EXPECT_EQ(error_of("pid: {kp: 1, kd: 2}"), "run.yaml: pid.kd: expected a known key here, got an unknown key");
}

TEST(Config, MissingRequiredKey) {
  EXPECT_EQ(error_of("pid: {ki: 1}"), "run.yaml: pid.kp: expected a number > 0, got nothing (the key is missing)");
}

TEST(Config, MissingSection) {
  EXPECT_EQ(error_of("other: {}"), "run.yaml: pid: expected a map, got nothing (the key is missing)");
}

TEST(Config, WrongType) {
  EXPECT_EQ(error_of("pid: {kp: fast}"), "run.yaml: pid.kp: expected a number > 0, got 'fast'");
  EXPECT_EQ(error_of("pid: {kp: 1, window: 2.5}"), "run.yaml: pid.window: expected an integer >= 1, got '2.5'");
  EXPECT_EQ(error_of("pid: {kp: [1, 2]}"), "run.yaml: pid.kp: expected a number > 0, got a sequence of 2");
}

TEST(Config, OutOfRange) {
  EXPECT_EQ(error_of("pid: {kp: -1}"), "run.yaml: pid.kp: expected a number > 0, got '-1'");
  EXPECT_EQ(error_of("pid: {kp: 1, mode: medium}"), "run.yaml: pid.mode: expected one of fast, slow, got 'medium'");
}

TEST(Config, NonFiniteNumbersAreRejected) {
  EXPECT_EQ(error_of("pid: {kp: .nan}"), "run.yaml: pid.kp: expected a number > 0, got '.nan'");
  EXPECT_EQ(error_of("pid: {kp: .inf}"), "run.yaml: pid.kp: expected a number > 0, got '.inf'");
}

TEST(Config, SyntaxErrorNamesTheLine) {
  try {
    ConfigDocument::from_string("a: 1\nb: [1, 2\n", "bad.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
}

TEST(Config, OverridesReplaceAndCreateKeys) {
  auto doc = ConfigDocument::from_string("pid: {kp: 1}\nclock: {mode: lockstep}", "run.yaml");
  doc.apply_override("pid.kp=4");
  doc.apply_override("pid.mode=slow");
  doc.apply_override("clock.mode=realtime");
  Pid p;
  load(doc.section("pid"), p);
  EXPECT_DOUBLE_EQ(p.kp, 4.0);
  EXPECT_EQ(p.mode, "slow");
  EXPECT_EQ(doc.root()["clock"]["mode"].as<std::string>(), "realtime");
  // An override of an unknown key is caught by the loader like any other.
  doc.apply_override("pid.typo=1");
  EXPECT_THROW(load(doc.section("pid"), p), ConfigError);
  EXPECT_THROW(doc.apply_override("no_equals_sign"), ConfigError);
  EXPECT_THROW(doc.apply_override("pid.kp.deeper=1"), ConfigError);
}

TEST(Config, SequenceOfMapsReportsTheIndex) {
  auto doc = ConfigDocument::from_string("ridges: [{a: 1}, {a: 2, b: 3}]", "w.yaml");
  std::vector<double> got;
  try {
    doc.reader().sequence("ridges", [&](ConfigReader& item, std::size_t) {
      double a = 0;
      item.required("a", a, Check<double>{});
      got.push_back(a);
    });
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "w.yaml: ridges[1].b: expected a known key here, got an unknown key");
  }
  EXPECT_EQ(got.size(), 2u);
}
