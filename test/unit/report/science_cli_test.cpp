// `floe science` end to end on a run folder without a log (samples.csv and
// config.yaml): the JSON block and the grids the library computes, error exits.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "../cli_fixture.hpp"
#include "floe/core/config.hpp"
#include "floe/core/csv.hpp"
#include "floe/gp/config.hpp"
#include "floe/report/science.hpp"

namespace {

using floe::test::CliResult;
using Result = CliResult;

const std::string kConfigPath = std::string(FLOE_SOURCE_DIR) + "/test/data/science_run/config.yaml";


class ScienceCli : public floe::test::CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    write("config.yaml", slurp(kConfigPath));
    std::ofstream s(dir_ + "/samples.csv");
    s << "t,seq,x,y,z,value,true_value\n";
    int seq = 0;
    for (double x = 5; x < 60; x += 10)
      for (double y = 5; y < 40; y += 10)
        for (double z = 2; z < 10; z += 3) {
          const double v = 1.5 * std::exp(-std::pow((x - 30) / 15, 2) - std::pow((y - 20) / 15, 2) - std::pow((z - 5) / 3, 2));
          s << 5 * seq << "," << seq << "," << x << "," << y << "," << z << "," << v << "," << v << "\n";
          ++seq;
        }
  }
  CliResult science(const std::string& arguments) const { return run("science " + arguments); }
};

TEST_F(ScienceCli, WritesTheBlockAndGridsOfTheLibrary) {
  const Result r = science(dir_ + " --grid 12,8,5 --draws 200 --seed 4");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = floe::core::ConfigDocument::load_file(dir_ + "/science.json");
  const YAML::Node s = doc.root()["science"];
  ASSERT_TRUE(s.IsMap());
  EXPECT_EQ(doc.root()["model_source"].as<std::string>().rfind("samples.csv", 0), 0u);
  EXPECT_DOUBLE_EQ(s["level"].as<double>(), 0.8);  // the config's report.hotspot_level
  EXPECT_DOUBLE_EQ(s["hyperparameters"]["signal_std"].as<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s["hyperparameters"]["lengthscales"][2].as<double>(), 2.5);
  EXPECT_DOUBLE_EQ(s["hyperparameters"]["noise_std"].as<double>(), 0.01);
  EXPECT_EQ(s["samples"].as<int>(), 6 * 4 * 3);

  // The same model through the library gives the same numbers.
  floe::gp::GpConfig cfg;
  floe::gp::load_gp_config(floe::core::ConfigDocument::load_file(kConfigPath).section("gp"), cfg);
  floe::gp::GaussianProcess gp = floe::gp::make_gp(cfg);
  const auto t = floe::core::read_numeric_csv(dir_ + "/samples.csv", {"x", "y", "z", "value"});
  std::uint64_t id = 1;
  for (const auto& row : t.rows) gp.add(id++, {row[2], row[3], row[4]}, row[5]);
  floe::world::MissionBox box;
  box.max = Eigen::Vector3d(60, 40, 10);
  floe::report::ScienceOptions o;
  o.level = 0.8;
  o.cells = Eigen::Vector3i(12, 8, 5);
  o.draws = 200;
  o.seed = 4;
  const auto res = floe::report::compute_science(gp, box, o);
  EXPECT_DOUBLE_EQ(s["volume"]["lo_m3"].as<double>(), res.estimates.volume_lo_m3);
  EXPECT_DOUBLE_EQ(s["volume"]["hi_m3"].as<double>(), res.estimates.volume_hi_m3);
  EXPECT_DOUBLE_EQ(s["inventory"]["mean_mg"].as<double>(), res.estimates.inventory_mg);
  EXPECT_DOUBLE_EQ(s["inventory"]["sd_mg"].as<double>(), res.estimates.inventory_sd_mg);
  EXPECT_DOUBLE_EQ(s["peak"]["value"].as<double>(), res.estimates.peak_value);
  // The truth block exists (the config has the world) and is sane for a well-sampled bump.
  ASSERT_TRUE(s["truth"].IsMap());
  EXPECT_GT(s["truth"]["iou"].as<double>(), 0.5);
  EXPECT_LT(s["truth"]["peak_location_error_m"].as<double>(), 3.0);

  const auto map = floe::core::read_numeric_csv(dir_ + "/science_map.csv", {"x", "y", "z", "mean", "sd", "p_exceed", "true"});
  EXPECT_EQ(map.rows.size(), 12u * 8u * 5u);
  const auto col = floe::core::read_numeric_csv(dir_ + "/science_column.csv", {"x", "y", "column_mg_m2", "column_sd_mg_m2"});
  EXPECT_EQ(col.rows.size(), 12u * 8u);
}

TEST_F(ScienceCli, BadArgumentsExitTwoWithOneLine) {
  Result r = science(dir_ + " --grid 12,8");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--grid"), std::string::npos) << r.err;
  r = science(dir_ + " --draws 3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("draws"), std::string::npos) << r.err;
  r = science(dir_ + "/nothing-here");
  EXPECT_EQ(r.code, 2);
  r = science(dir_ + " --level high");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--level"), std::string::npos) << r.err;
}

}  // namespace
