// `floe plan` end to end: answers on stdout, and every kind of bad input
// -> exit 2 with one line naming the file and the field.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "floe/core/config.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/ltp_objective.hpp"
#include "floe/planning/problem_file.hpp"

namespace fp = floe::planning;

namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

// An answer without its solve_time_s, for comparing runs.
std::string without_time(std::string out) {
  const auto at = out.find("\"solve_time_s\"");
  const auto end = out.find(',', at);
  if (at != std::string::npos && end != std::string::npos) out.erase(at, end - at);
  return out;
}

class PlanCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("floe_plan_cli_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    const fp::GeneratedLtp g = fp::generate_ltp(20, 3);
    ltp_ = fp::problem_json(g.problem, g.gp);
    const fp::GeneratedStp s = fp::generate_stp(0, 4);
    stp_ = fp::problem_json(s.problem, s.gp);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  CliRun run(const std::string& args) {
    const std::string out = (dir_ / "out.txt").string(), err = (dir_ / "err.txt").string();
    const int status = std::system((std::string("'") + FLOE_BIN_DIR + "/floe' plan " + args + " > '" + out + "' 2> '" + err + "'").c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream o(out), e(err);
    std::stringstream so, se;
    so << o.rdbuf();
    se << e.rdbuf();
    r.out = so.str();
    r.err = se.str();
    return r;
  }
  // The LTP file with one substring replaced (must occur).
  std::string ltp_with(const std::string& from, const std::string& to) {
    std::string t = ltp_;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  }
  void expect_error(const std::string& name, const std::string& text, const std::string& field) {
    const std::string path = write(name, text);
    const CliRun r = run("'" + path + "'");
    EXPECT_EQ(r.code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << name << " should name " << field << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }

  std::filesystem::path dir_;
  std::string ltp_, stp_;
};

}  // namespace

TEST_F(PlanCli, AnswersInTheSpecFormat) {
  const CliRun r = run("'" + write("p.json", ltp_) + "' --repeat 3");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto a = floe::core::ConfigDocument::from_string(r.out, "answer");
  const std::vector<std::string> keys = {"status", "objective", "iterations", "solve_time_s", "inputs", "states",
                                         "max_constraint_violation"};
  std::vector<std::string> got;
  for (const auto& kv : a.root()) got.push_back(kv.first.as<std::string>());
  EXPECT_EQ(got, keys);
  EXPECT_EQ(a.root()["status"].as<std::string>(), "solved");
  EXPECT_EQ(a.root()["inputs"].size(), 20u);
  EXPECT_EQ(a.root()["states"].size(), 20u);
  EXPECT_EQ(a.root()["states"][0].size(), 5u);
  EXPECT_GT(a.root()["solve_time_s"].as<double>(), 0.0);

  const CliRun s = run("'" + write("s.json", stp_) + "' --hessian lbfgs --ipopt mu_strategy=adaptive");
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_NE(s.out.find("\"inputs\""), std::string::npos);

  const CliRun m = run("'" + write("m.json", ltp_) + "' --multistart 3 --verbose");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.err.find("start 2"), std::string::npos) << m.err;
}

TEST_F(PlanCli, Help) {
  const CliRun r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--multistart"), std::string::npos);
}

TEST_F(PlanCli, MalformedJson) { expect_error("bad.json", "{\"kind\": \"ltp\", \"gp\": [1, 2", "bad.json"); }

TEST_F(PlanCli, BoundsLoAboveHi) {
  expect_error("u.json", ltp_with("\"u\":[2,2]", "\"u\":[3,2]"), "bounds.u: expected [lo, hi] with lo <= hi, got [3, 2]");
}

TEST_F(PlanCli, NotANumber) {
  const std::string t = std::regex_replace(ltp_, std::regex("\"draft\":[-+0-9.eE]+"), "\"draft\":NaN");
  ASSERT_NE(t, ltp_);
  expect_error("nan.json", t, "ice.draft");
}

TEST_F(PlanCli, NanInAnArray) {
  const std::string t = std::regex_replace(ltp_, std::regex("\"q\":\\[[^,]+,"), "\"q\":[NaN,");
  ASSERT_NE(t, ltp_);
  expect_error("nan2.json", t, "bounds.q: expected a sequence of 2 finite numbers, got [NaN,");
}

TEST_F(PlanCli, WrongSizes) {
  expect_error("state.json", ltp_with("\"state\":[", "\"state\":[1,"), "state");
  // initial_inputs with 2 rows for a 20-step horizon.
  std::string t = ltp_;
  t.insert(t.rfind('}'), ",\"initial_inputs\":[[2,0,0],[2,0,0]]");
  expect_error("rows.json", t, "initial_inputs: expected 20 rows");
  std::string s = stp_;
  const auto at = s.find("\"inputs\":[[");
  ASSERT_NE(at, std::string::npos);
  s.insert(at + 11, "1,");  // first reference row 4 wide
  expect_error("ref.json", s, "reference.inputs[0]");
}

TEST_F(PlanCli, UnknownKeyAndMissingKey) {
  expect_error("unknown.json", ltp_with("\"kind\":\"ltp\"", "\"kind\":\"ltp\",\"colour\":1"), "colour");
  expect_error("missing.json", ltp_with("\"horizon\":{\"steps\":20,", "\"horizon\":{"), "horizon.steps");
  expect_error("kind.json", ltp_with("\"kind\":\"ltp\"", "\"kind\":\"mtp\""), "kind");
}

TEST_F(PlanCli, BadArguments) {
  const std::string p = write("p.json", ltp_);
  for (const std::string& args : std::vector<std::string>{"--repeat 0 '" + p + "'", "--hessian newton '" + p + "'", "--ipopt tol '" + p + "'",
                                 "--ipopt no_such_option=3 '" + p + "'", "--bogus '" + p + "'", std::string()}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
  }
  const CliRun m = run("--multistart 4 '" + write("s.json", stp_) + "'");
  EXPECT_EQ(m.code, 2);
}

TEST_F(PlanCli, InfeasibleProblemIsAnAnswer) {
  const fp::GeneratedLtp g = fp::generate_ltp(20, 3);
  fp::LtpProblem p = g.problem;
  p.constraints.ice_draft = 40.0;  // ice margin below the deepest allowed depth
  const CliRun inf = run("'" + write("inf2.json", fp::problem_json(p, g.gp)) + "'");
  ASSERT_EQ(inf.code, 0) << inf.err;
  EXPECT_NE(inf.out.find("\"status\":\"infeasible\""), std::string::npos) << inf.out;

  // Starting inside a ridge, too deep inside to leave it in one step.
  fp::LtpProblem q = g.problem;
  q.state << 100, 100, 5, 0, 0.0;
  const CliRun ridge = run("'" + write("inf3.json", fp::problem_json(q, g.gp)) + "'");
  ASSERT_EQ(ridge.code, 0) << ridge.err;
  EXPECT_NE(ridge.out.find("\"status\":\"infeasible\""), std::string::npos) << ridge.out;
}

// An STP whose reference rolls out feasibly is answered with the reference
// (the optimum, objective 0) without Ipopt, as floe-stp does; --no-certify
// runs Ipopt from the default guess and ends at the same inputs; a reference
// that would cross a ridge is not certified and the solve deviates.
TEST_F(PlanCli, CertifiesAFeasibleStpReference) {
  std::ifstream in(std::string(FLOE_SHARED_DIR) + "/reference/planning/instances/stp_s01.json");
  std::stringstream text;
  text << in.rdbuf();
  const std::string feasible = write("stp.json", text.str());
  const auto answer = [](const CliRun& r) { return floe::core::ConfigDocument::from_string(r.out, "answer"); };

  const CliRun c = run("'" + feasible + "' --repeat 3");
  ASSERT_EQ(c.code, 0) << c.err;
  const auto ca = answer(c);
  EXPECT_EQ(ca.root()["iterations"].as<int>(), 0);
  EXPECT_EQ(ca.root()["objective"].as<double>(), 0.0);
  EXPECT_LE(ca.root()["max_constraint_violation"].as<double>(), 1e-6);

  const CliRun s = run("'" + feasible + "' --no-certify");
  ASSERT_EQ(s.code, 0) << s.err;
  const auto sa = answer(s);
  EXPECT_GT(sa.root()["iterations"].as<int>(), 0);
  EXPECT_LE(sa.root()["objective"].as<double>(), 1e-9);
  for (std::size_t k = 0; k < 10; ++k)
    for (std::size_t i = 0; i < 3; ++i)
      EXPECT_NEAR(sa.root()["inputs"][k][i].as<double>(), ca.root()["inputs"][k][i].as<double>(), 1e-5);

  // A thin ridge (0.15 m) on the reference's 7th state, 2.8 m ahead.
  std::string blocked = text.str();
  const std::string ridges = "\"ridges\":[";
  const auto at = blocked.find(ridges);
  ASSERT_NE(at, std::string::npos);
  blocked.insert(at + ridges.size(), "{\"center\":[21.172,23.448,0.0],\"semi_axes\":[0.15,0.15,20.0]},");
  const CliRun b = run("'" + write("blocked.json", blocked) + "'");
  ASSERT_EQ(b.code, 0) << b.err;
  const auto ba = answer(b);
  EXPECT_EQ(ba.root()["status"].as<std::string>(), "solved");
  EXPECT_GT(ba.root()["iterations"].as<int>(), 0);
  EXPECT_GT(ba.root()["objective"].as<double>(), 1e-6);
  EXPECT_LE(ba.root()["max_constraint_violation"].as<double>(), 1e-6);
}

// The multistart's answer does not depend on the number of threads.
TEST_F(PlanCli, MultistartAnswerIsIndependentOfThreads) {
  const std::string path = write("p.json", ltp_);
  const CliRun one = run("'" + path + "' --multistart 4 --threads 1");
  const CliRun two = run("'" + path + "' --multistart 4 --threads 2");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_EQ(without_time(one.out), without_time(two.out));
  EXPECT_NE(one.out.find("\"iterations\""), std::string::npos);
  EXPECT_EQ(run("'" + path + "' --multistart 4 --threads 0").code, 2);
}

TEST_F(PlanCli, AnswerIsIndependentOfGpThreads) {
  // 100 samples: above GpRewardCost::kParallelMinSamples, so the split is used.
  const fp::GeneratedLtp g = fp::generate_ltp(100, 5);
  const std::string path = write("g.json", fp::problem_json(g.problem, g.gp));
  const CliRun one = run("'" + path + "' --gp-threads 1");
  const CliRun two = run("'" + path + "' --gp-threads 2");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_EQ(without_time(one.out), without_time(two.out));
  const CliRun bad = run("'" + path + "' --gp-threads 0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--gp-threads"), std::string::npos) << bad.err;
}

// Physical ranges, the same as the mission config's where both exist
// (floe/core/limits.hpp): refused before any solve, naming the field.
TEST_F(PlanCli, OutOfRangeValuesAreRefused) {
  expect_error("u0.json", ltp_with("\"u\":[2,2]", "\"u\":[0,0]"),
               "bounds.u: expected [lo, hi] with 0 < lo <= hi <= 20 m/s, got [0, 0]");
  expect_error("uneg.json", ltp_with("\"u\":[2,2]", "\"u\":[-2,-1]"),
               "bounds.u: expected [lo, hi] with 0 < lo <= hi <= 20 m/s, got [-2, -1]");
  expect_error("theta.json", std::regex_replace(ltp_, std::regex("\"theta\":\\[[^\\]]*\\]"), "\"theta\":[-1.56,1.56]"),
               "bounds.theta: expected [lo, hi] with -89 deg < lo <= hi < 89 deg");
  expect_error("x.json", std::regex_replace(ltp_, std::regex("\"state\":\\[[^,]+,"), "\"state\":[1e308,"),
               "state: expected [x, y, z, theta, psi] with |x|, |y| <= 10000000 m, |z| <= 11000 m");
  expect_error("dt.json", std::regex_replace(ltp_, std::regex("\"dt\":[-+0-9.eE]+"), "\"dt\":1e300"),
               "horizon.dt: expected a number in [0.001, 3600], got '1e300'");
  expect_error("steps.json", ltp_with("\"steps\":20", "\"steps\":1001"),
               "horizon.steps: expected an integer in [1, 1000], got '1001'");
  expect_error("w.json", std::regex_replace(ltp_, std::regex("\"variance\":[-+0-9.eE]+"), "\"variance\":1e300"),
               "weights.variance: expected a number in [0, 1000000000]");
}

TEST_F(PlanCli, StructuralGarbageIsRefused) {
  // Duplicate keys: yaml-cpp would keep one of them silently.
  expect_error("dup.json", ltp_with("\"kind\":\"ltp\"", "\"kind\":\"stp\",\"kind\":\"ltp\""),
               "kind: expected each key once in a map, got 'kind' again");
  // An explicit null is not "absent".
  std::string t = ltp_;
  t.insert(t.rfind('}'), ",\"initial_inputs\":null");
  expect_error("null.json", t, "initial_inputs: expected a value, got null");
  // Hexadecimal numbers, quoted numbers.
  expect_error("hex.json", ltp_with("\"steps\":20", "\"steps\":0x14"), "horizon.steps: expected an integer");
  expect_error("quoted.json", ltp_with("\"steps\":20", "\"steps\":\"20\""), "horizon.steps");
  // The gp block is required for an STP as well.
  const auto gp_at = stp_.find(",\"gp\":{");
  ASSERT_NE(gp_at, std::string::npos);
  const auto state_at = stp_.find(",\"state\":", gp_at);
  expect_error("nogp.json", stp_.substr(0, gp_at) + stp_.substr(state_at), "gp: expected a map, got nothing");
}

TEST_F(PlanCli, SizeLimitsAreRefusedAtOnce) {
  // 20000 GP samples once grew floe plan to 3.2 GB; the limit is 5000.
  std::string rows = "\"X\":[", ys = "\"y\":[";
  for (int i = 0; i < 20000; ++i) {
    rows += (i ? ",[" : "[") + std::to_string(i % 300) + ",1,10]";
    ys += (i ? ",0.5" : "0.5");
  }
  const auto x_at = ltp_.find("\"X\":[");
  const auto y_end = ltp_.find(']', ltp_.find("\"y\":[")) + 1;
  ASSERT_NE(x_at, std::string::npos);
  std::string big = ltp_;
  big.replace(x_at, y_end - x_at, rows + "]," + ys + "]");
  expect_error("big.json", big, "gp.X: expected at most 5000 samples, got 20000");
}

TEST_F(PlanCli, BloomObjectiveRoundTripsAndPaperFilesStayAsTheyWere) {
  // Without `objective` a file is the paper's problem, and a paper problem is
  // written without the Bloom fields (files unchanged).
  EXPECT_EQ(ltp_.find("objective"), std::string::npos);
  const auto paper = fp::parse_problem(floe::core::ConfigDocument::from_string(ltp_, "p.json"));
  ASSERT_TRUE(paper.ltp);
  EXPECT_EQ(paper.ltp->weights.objective, fp::LtpObjective::Paper);
  const std::string bloom_text = ltp_with("\"input\":[1,1,1]", "\"input\":[1,1,1],\"objective\":\"bloom\",\"level_set\":40,\"level\":0.9");
  const auto bloom = fp::parse_problem(floe::core::ConfigDocument::from_string(bloom_text, "b.json"));
  ASSERT_TRUE(bloom.ltp);
  EXPECT_EQ(bloom.ltp->weights.objective, fp::LtpObjective::Bloom);
  EXPECT_EQ(bloom.ltp->weights.level_set, 40.0);
  EXPECT_EQ(bloom.ltp->weights.level, 0.9);
  const fp::GeneratedLtp g = fp::generate_ltp(20, 3);
  const auto again = fp::parse_problem(floe::core::ConfigDocument::from_string(fp::problem_json(bloom.ltp.value(), g.gp), "w.json"));
  EXPECT_EQ(again.ltp->weights.objective, fp::LtpObjective::Bloom);
  EXPECT_EQ(again.ltp->weights.level_set, 40.0);
  EXPECT_EQ(again.ltp->weights.level, 0.9);
  // The Bloom problem solves, to a different plan from the paper's.
  const CliRun p = run("'" + write("p.json", ltp_) + "'");
  const CliRun b = run("'" + write("b.json", bloom_text) + "'");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("\"status\":\"solved\""), std::string::npos) << b.out;
  EXPECT_NE(without_time(b.out), without_time(p.out));
  expect_error("o.json", ltp_with("\"input\":[1,1,1]", "\"input\":[1,1,1],\"objective\":\"straddle\""), "weights.objective");
}

// floe plan --warm: a plan sequence (README.md "Plan sequence files") solved per mode.
namespace {

std::string sequence_of(const std::vector<std::string>& entries, const std::string& kind = "stp",
                        const std::string& format = "floe-plan-sequence") {
  std::string s = "{\"format\": \"" + format + "\", \"version\": 1, \"kind\": \"" + kind + "\", \"problems\": [";
  for (std::size_t i = 0; i < entries.size(); ++i) s += (i ? ", " : "") + entries[i];
  return s + "]}";
}

std::string entry(double t, const std::string& problem, const std::string& previous = "") {
  return "{\"t\": " + std::to_string(t) + (previous.empty() ? "" : ", \"previous\": " + previous) +
         ", \"problem\": " + problem + "}";
}

}  // namespace

TEST_F(PlanCli, WarmSequenceReportsEveryMode) {
  const std::string path = write("seq.json", sequence_of({entry(1.0, stp_), entry(1.2, stp_)}));
  const CliRun r = run("--warm '" + path + "' --per-problem");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto a = floe::core::ConfigDocument::from_string(r.out, "report");
  EXPECT_EQ(a.root()["problems"].as<int>(), 2);
  for (const char* mode : {"off", "primal", "primal_dual"}) {
    ASSERT_TRUE(a.root()["modes"][mode].IsMap()) << mode << ": " << r.out;
    EXPECT_EQ(a.root()["modes"][mode]["infeasible"].as<int>(), 0) << mode;
  }
  EXPECT_EQ(a.root()["per_problem"].size(), 2u);
}

TEST_F(PlanCli, BadWarmSequences) {
  const auto expect_warm_error = [&](const std::string& name, const std::string& text, const std::string& field) {
    const std::string path = write(name, text);
    const CliRun r = run("--warm '" + path + "'");
    EXPECT_EQ(r.code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << name << " should name " << field << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  expect_warm_error("format.json", sequence_of({entry(1.0, stp_)}, "stp", "plans"), "format");
  expect_warm_error("kind.json", sequence_of({entry(1.0, ltp_)}), "problems[0].problem.kind");
  expect_warm_error("order.json", sequence_of({entry(2.0, stp_), entry(1.0, stp_)}), "problems[1].t");
  expect_warm_error("empty.json", sequence_of({}), "problems");
  expect_warm_error("previous.json",
                    sequence_of({entry(1.0, stp_, "{\"t0\": 0.8, \"dt\": 0.2, \"initial_state\": [0, 0, 10, 0, 0], "
                                                  "\"inputs\": [[2, 0, 0]]}")}),
                    "problems[0].previous.inputs");
  expect_warm_error("late.json",
                    sequence_of({entry(1.0, stp_, "{\"t0\": 1.5, \"dt\": 0.2, \"initial_state\": [0, 0, 10, 0, 0], "
                                                  "\"inputs\": [[2, 0, 0]]}")}),
                    "problems[0].previous");
  std::string bad_bounds = stp_;
  const auto at = bad_bounds.find("\"u\":[");
  ASSERT_NE(at, std::string::npos) << stp_.substr(0, 400);
  bad_bounds.insert(at + 5, "9,");  // [9, lo, hi]: three numbers
  expect_warm_error("bounds.json", sequence_of({entry(1.0, bad_bounds)}), "problems[0].problem.bounds.u");
  const CliRun r = run("--warm '" + write("ok.json", sequence_of({entry(1.0, stp_)})) + "' --modes off,cold");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--modes"), std::string::npos) << r.err;
}
