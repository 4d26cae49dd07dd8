// load_gp_object: the planning-problem `gp` object and its errors.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "floe/core/config.hpp"
#include "floe/gp/gaussian_process.hpp"
#include "gp_test_support.hpp"

namespace floe::gp {
namespace {

const char* kGood = R"({"gp": {"signal_std": 0.175, "lengthscales": [125.0, 125.0, 6.3], "noise_std": 0.001,
  "prior_mean": {"type": "gaussian", "amplitude": 1.0, "center": [150.0, 150.0, 10.0], "lengthscales": [125.0, 125.0, 6.3]},
  "X": [[20, 21, 8], [28, 27, 10.5], [35, 34, 12.8], [40, 41, 12]], "y": [0.0018, 0.0004, 0.001, 0.002]}})";

GaussianProcess load(const std::string& text) {
  const auto doc = floe::core::ConfigDocument::from_string(text, "p.json");
  return load_gp_object(doc.section("gp"));
}

std::string error_of(const std::string& text) {
  return test::config_error([&] { load(text); });
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(GpLoad, ReadsTheObject) {
  const GaussianProcess gp = load(kGood);
  EXPECT_EQ(gp.size(), 4u);
  EXPECT_DOUBLE_EQ(gp.hyperparameters().signal_std, 0.175);
  EXPECT_DOUBLE_EQ(gp.hyperparameters().lengthscales[2], 6.3);
  EXPECT_DOUBLE_EQ(gp.hyperparameters().noise_std, 0.001);
  EXPECT_EQ(gp.prior_mean().kind, PriorMean::Kind::Gaussian);
  EXPECT_DOUBLE_EQ(gp.prior_mean().center[0], 150.0);
  EXPECT_DOUBLE_EQ(gp.values()[3], 0.002);
  EXPECT_DOUBLE_EQ(gp.positions()(2, 1), 10.5);
  EXPECT_EQ(gp.diagonal(), 1e-6);  // no jitter with the paper's values
}

TEST(GpLoad, ConstantPriorAndNoData) {
  const GaussianProcess gp = load(R"({"gp": {"signal_std": 1, "lengthscales": [1, 2, 3], "noise_std": 0.1,
    "prior_mean": {"type": "constant", "value": 0.5}, "X": [], "y": []}})");
  EXPECT_EQ(gp.size(), 0u);
  EXPECT_EQ(gp.prior_mean().kind, PriorMean::Kind::Constant);
  EXPECT_DOUBLE_EQ(gp.predict({1, 2, 3}, Derivatives::None).mean, 0.5);
}

TEST(GpLoad, ErrorsNameTheField) {
  EXPECT_EQ(error_of(replace(kGood, "[35, 34, 12.8]", "[35, 34]")),
            "p.json: gp.X[2]: expected a sequence of 3 finite numbers, got a sequence of 2");
  EXPECT_EQ(error_of(replace(kGood, "[35, 34, 12.8]", "[35, \"a\", 1]")),
            "p.json: gp.X[2]: expected a sequence of 3 finite numbers, got a sequence of 3");
  EXPECT_EQ(error_of(replace(kGood, ", 0.002]", "]")),
            "p.json: gp.y: expected a sequence of 4 finite numbers (one per row of X), got a sequence of 3");
  EXPECT_EQ(error_of(replace(kGood, "[125.0, 125.0, 6.3], \"noise", "[125.0, -1, 6.3], \"noise")),
            "p.json: gp.lengthscales: expected a sequence of 3 numbers in [0.001, 10000000] m, got a sequence of 3");
  EXPECT_EQ(error_of(replace(kGood, "[125.0, 125.0, 6.3], \"noise", "[125.0, 6.3], \"noise")),
            "p.json: gp.lengthscales: expected a sequence of 3 numbers in [0.001, 10000000] m, got a sequence of 2");
  EXPECT_EQ(error_of(replace(kGood, "\"signal_std\": 0.175", "\"signal_std\": 0")),
            "p.json: gp.signal_std: expected a number in (0, 10000], got '0'");
  EXPECT_EQ(error_of(replace(kGood, "\"noise_std\": 0.001", "\"noise_std\": -0.001")),
            "p.json: gp.noise_std: expected a number in [0, 10000], got '-0.001'");
  EXPECT_EQ(error_of(replace(kGood, "\"gaussian\"", "\"linear\"")),
            "p.json: gp.prior_mean.type: expected one of gaussian, constant, got 'linear'");
  EXPECT_EQ(error_of(replace(kGood, "\"amplitude\": 1.0, \"center\": [150.0, 150.0, 10.0], ", "")),
            "p.json: gp.prior_mean.center: expected [x, y, z] with |x|, |y| <= 10000000 m, |z| <= 11000 m, got nothing "
            "(the key is missing)");
  EXPECT_EQ(error_of(replace(kGood, "\"X\": [[20, 21, 8],", "\"X\": 3, \"Z\": [[20, 21, 8],")),
            "p.json: gp.X: expected a sequence of [x, y, z] positions, got '3'");
  EXPECT_EQ(error_of(replace(kGood, "\"noise_std\": 0.001,", "\"noise_std\": 0.001, \"extra\": 1,")),
            "p.json: gp.extra: expected a known key here, got an unknown key");
}

TEST(GpLoad, ReadsTheReferenceInstances) {
  const std::string file = std::string(FLOE_SHARED_DIR) + "/reference/planning/instances/ltp_n0400_s2.json";
  if (!std::ifstream(file)) GTEST_SKIP() << file << " is absent";
  const auto doc = floe::core::ConfigDocument::load_file(file);
  const GaussianProcess gp = load_gp_object(doc.section("gp"));
  EXPECT_EQ(gp.size(), 400u);
  const PointPrediction p = gp.predict({150, 150, 10}, Derivatives::Hessian);
  EXPECT_TRUE(std::isfinite(p.mean) && std::isfinite(p.variance) && p.variance >= 0);
  EXPECT_TRUE(p.variance_hessian.allFinite() && p.mean_hessian.allFinite());
}

}  // namespace
}  // namespace floe::gp
