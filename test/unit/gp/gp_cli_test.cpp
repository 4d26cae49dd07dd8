// `floe gp` end to end: predictions vs the library, error exits.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "../cli_fixture.hpp"
#include "floe/core/config.hpp"
#include "floe/core/csv.hpp"
#include "floe/gp/gaussian_process.hpp"

namespace floe::gp {
namespace {

using Result = floe::test::CliResult;
using GpCli = floe::test::CliFixture;

const char* kModel = R"({"signal_std": 0.175, "lengthscales": [125.0, 125.0, 6.3], "noise_std": 0.001,
  "prior_mean": {"type": "gaussian", "amplitude": 1.0, "center": [150.0, 150.0, 10.0], "lengthscales": [125.0, 125.0, 6.3]},
  "X": [[20, 21, 8], [28, 27, 10.5], [35, 34, 12.8], [40, 41, 12], [48, 50, 11]], "y": [0.0018, 0.0004, 0.001, 0.002, 0.003]})";

TEST_F(GpCli, PredictMatchesTheLibrary) {
  const std::string model = write("model.json", kModel);
  const std::string problem = write("problem.json", std::string("{\"kind\": \"ltp\", \"gp\": ") + kModel + "}");
  const std::string points = write("points.csv", "x,y,z\n30,30,10\n150,150,10\n# comment\n299,1,29\n");
  const auto doc = floe::core::ConfigDocument::load_file(model);
  const GaussianProcess gp = load_gp_object(doc.reader());
  for (const std::string& file : {model, problem}) {
    for (bool grad : {false, true}) {
      const Result r = run("gp predict " + file + " " + points + (grad ? " --grad" : ""));
      ASSERT_EQ(r.code, 0) << r.err;
      const auto table = floe::core::parse_numeric_csv(r.out, "stdout", {"mean", "variance"});
      ASSERT_EQ(table.rows.size(), 3u);
      EXPECT_EQ(table.header.size(), grad ? 8u : 2u);
      const Eigen::Vector3d p[3] = {{30, 30, 10}, {150, 150, 10}, {299, 1, 29}};
      for (int i = 0; i < 3; ++i) {
        const PointPrediction e = gp.predict(p[i], Derivatives::Gradient);
        EXPECT_EQ(table.rows[i][0], e.mean);
        EXPECT_EQ(table.rows[i][1], e.variance);
        if (grad) {
          for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(table.rows[i][2 + a], e.mean_gradient[a]);
            EXPECT_EQ(table.rows[i][5 + a], e.variance_gradient[a]);
          }
        }
      }
    }
  }
}

TEST_F(GpCli, LoglikAndFit) {
  const std::string model = write("model.json", kModel);
  const auto doc = floe::core::ConfigDocument::load_file(model);
  const GaussianProcess gp = load_gp_object(doc.reader());
  const Result l = run("gp loglik " + model);
  ASSERT_EQ(l.code, 0) << l.err;
  EXPECT_EQ(std::stod(l.out), gp.log_marginal_likelihood());
  const Result f = run("gp fit " + model + " --starts 2 --seed 3 --learn-noise");
  ASSERT_EQ(f.code, 0) << f.err;
  const auto fit = floe::core::ConfigDocument::from_string(f.out, "fit.json");
  for (const char* key : {"signal_std", "lengthscales", "noise_std", "log_marginal_likelihood", "iterations"})
    EXPECT_TRUE(fit.root()[key].IsDefined()) << key << " in " << f.out;
  EXPECT_GE(fit.root()["log_marginal_likelihood"].as<double>(), gp.log_marginal_likelihood() - 1e-9);
  EXPECT_EQ(fit.root()["lengthscales"].size(), 3u);
}

TEST_F(GpCli, ErrorsExitTwoNamingTheField) {
  const std::string points = write("points.csv", "x,y,z\n1,2,3\n");
  std::string bad = kModel;
  bad.replace(bad.find("[35, 34, 12.8]"), 14, "[35, 34]");
  const std::string bad_model = write("bad.json", bad);
  Result r = run("gp predict " + bad_model + " " + points);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(bad_model + ": X[2]: expected a sequence of 3 finite numbers, got a sequence of 2"), std::string::npos) << r.err;

  const std::string bad_problem = write("bad_problem.json", "{\"kind\": \"ltp\", \"gp\": " + bad + "}");
  r = run("gp loglik " + bad_problem);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(": gp.X[2]: expected a sequence of 3 finite numbers"), std::string::npos) << r.err;

  std::string short_y = kModel;
  short_y.replace(short_y.find(", 0.003]"), 8, "]");
  r = run("gp loglik " + write("short.json", short_y));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("y: expected a sequence of 5 finite numbers (one per row of X), got a sequence of 4"), std::string::npos) << r.err;

  std::string neg = kModel;
  neg.replace(neg.find("[125.0, 125.0, 6.3]"), 19, "[125.0, 0.0, 6.3]");
  r = run("gp fit " + write("neg.json", neg));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("lengthscales: expected a sequence of 3 numbers in [0.001, 10000000] m"), std::string::npos) << r.err;

  const std::string model = write("model.json", kModel);
  r = run("gp predict " + model + " " + write("nocol.csv", "x,y\n1,2\n"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nocol.csv"), std::string::npos) << r.err;
  r = run("gp predict " + model + " " + write("nan.csv", "x,y,z\n1,abc,3\n"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nan.csv:2"), std::string::npos) << r.err;
  r = run("gp predict " + model + " " + dir_ + "/missing.csv");
  EXPECT_EQ(r.code, 2);
  r = run("gp loglik " + write("syntax.json", "{\"X\": [1, 2"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("syntax.json"), std::string::npos) << r.err;
  r = run("gp predict " + model);
  EXPECT_EQ(r.code, 2);
  r = run("gp fit " + model + " --starts 0");
  EXPECT_EQ(r.code, 2);
  r = run("gp fit " + model + " --bogus");
  EXPECT_EQ(r.code, 2);
  r = run("gp frobnicate");
  EXPECT_EQ(r.code, 2);
  r = run("gp");
  EXPECT_EQ(r.code, 2);
}

TEST_F(GpCli, HelpOnEachSubcommand) {
  for (const char* sub : {"", "predict ", "fit ", "loglik "}) {
    const Result r = run(std::string("gp ") + sub + "--help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("usage: floe gp"), std::string::npos) << sub;
  }
}

}  // namespace
}  // namespace floe::gp
