// floe gp: the GP spatial model outside a mission: predictions at points,
// hyperparameter fit, log marginal likelihood of a model file.
//
// MODEL.json is the `gp` object of shared/spec/planning-problem.md, either as
// the file's top level or under a top-level `gp` key (a whole problem file).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "floe/core/args.hpp"
#include "floe/core/config.hpp"
#include "floe/core/csv.hpp"
#include "floe/core/json.hpp"
#include "floe/core/limits.hpp"
#include "floe/gp/fit.hpp"
#include "floe/gp/gaussian_process.hpp"

namespace {

using floe::core::InputError;
using floe::core::UsageError;
using namespace floe::gp;

const char* const kGpUsage = "floe gp predict|fit|loglik ...   (floe gp <subcommand> --help for details)";
const char* const kModelHelp =
    "MODEL.json   the `gp` object of a planning-problem file (shared/spec/planning-problem.md):\n"
    "             {signal_std, lengthscales[3], noise_std, prior_mean{type: gaussian|constant, ...},\n"
    "             X[[x,y,z]...], y[...]} (m NED, mg/m^3), either as the top level of the file or\n"
    "             under a top-level `gp` key (a whole problem file). JSON or YAML, at most 5000\n"
    "             samples (README, \"Input limits and checks\").\n";

const char* const kPredictUsage = "floe gp predict MODEL.json POINTS.csv [--grad]";
const char* const kPredictHelp =
    "\n"
    "Posterior mean m(p) (prior included) and latent variance V(p) (noise excluded) at points.\n"
    "\n"
    "POINTS.csv   header with columns x,y,z (m, NED; other columns ignored), |x|, |y| <= 1e7 m,\n"
    "             |z| <= 11000 m, at most 1000000 rows.\n"
    "Output       CSV on stdout, %.17g: mean,variance (mg/m^3, (mg/m^3)^2) and with --grad also\n"
    "             dmean_dx,dmean_dy,dmean_dz,dvar_dx,dvar_dy,dvar_dz (per metre).\n";

const char* const kFitUsage = "floe gp fit MODEL.json [--learn-noise] [--starts K] [--seed S]";
const char* const kFitHelp =
    "\n"
    "Maximises the log marginal likelihood over sigma and the lengthscales (and sigma_n with\n"
    "--learn-noise) in log space with NLopt LD_LBFGS, from the file's hyperparameters and\n"
    "K - 1 more starts drawn from seed S (default K = 4, S = 1). Bounds: sigma [0.01, 10],\n"
    "lengthscales [1, 1000] m, sigma_n [1e-4, 1]. The prior mean is kept.\n"
    "Output       JSON {signal_std, lengthscales, noise_std, log_marginal_likelihood, iterations}\n"
    "             (iterations = objective+gradient evaluations over all starts).\n";

const char* const kLoglikUsage = "floe gp loglik MODEL.json";
const char* const kLoglikHelp =
    "\n"
    "Prints log p(y | X, hyperparameters) (nats, %.17g) of the file's model:\n"
    "-1/2 r^T K^-1 r - 1/2 log det K - n/2 log(2 pi), r = y - m0(X), K = C + (sigma_n^2 + jitter) I.\n";

GaussianProcess load_model(const std::string& path) {
  const auto doc = floe::core::ConfigDocument::load_file(path);
  const YAML::Node gp = doc.root()["gp"];
  if (gp.IsDefined() && !gp.IsNull()) return load_gp_object(doc.section("gp"));
  return load_gp_object(doc.reader());
}

bool help(floe::core::Args& args, const char* usage, const char* text) {
  if (!args.help_requested()) return false;
  std::cout << "usage: " << usage << "\n" << text << "\n" << kModelHelp;
  return true;
}

int run_predict(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, kPredictUsage);
  if (help(args, kPredictUsage, kPredictHelp)) return 0;
  const bool grad = args.flag("--grad");
  const auto files = args.positionals(2, 2);
  const GaussianProcess gp = load_model(files[0]);
  const floe::core::CsvTable table = floe::core::read_numeric_csv(files[1], {"x", "y", "z"});
  const std::size_t cx = table.column("x"), cy = table.column("y"), cz = table.column("z");
  std::vector<double> xyz(3 * table.rows.size());
  namespace limits = floe::core::limits;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    xyz[3 * i] = table.rows[i][cx];
    xyz[3 * i + 1] = table.rows[i][cy];
    xyz[3 * i + 2] = table.rows[i][cz];
    const auto check = [&](const char* column, double v, double limit) {
      if (std::abs(v) <= limit) return;
      std::ostringstream msg;
      msg.precision(17);
      msg << files[1] << ":" << table.lines[i] << ": column '" << column << "': expected |" << column
          << "| <= " << limit << " m, got " << v;
      throw InputError(msg.str());
    };
    check("x", xyz[3 * i], limits::kMaxHorizontal);
    check("y", xyz[3 * i + 1], limits::kMaxHorizontal);
    check("z", xyz[3 * i + 2], limits::kMaxDepth);
  }
  std::vector<PointPrediction> out(table.rows.size());
  gp.predict_points(xyz.data(), out.size(), grad ? Derivatives::Gradient : Derivatives::None, out.data());
  std::fputs(grad ? "mean,variance,dmean_dx,dmean_dy,dmean_dz,dvar_dx,dvar_dy,dvar_dz\n" : "mean,variance\n", stdout);
  for (const auto& p : out) {
    std::printf("%.17g,%.17g", p.mean, p.variance);
    if (grad)
      std::printf(",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", p.mean_gradient[0], p.mean_gradient[1], p.mean_gradient[2],
                  p.variance_gradient[0], p.variance_gradient[1], p.variance_gradient[2]);
    std::fputc('\n', stdout);
  }
  return std::fflush(stdout) == 0 ? 0 : 1;
}

int run_fit(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, kFitUsage);
  if (help(args, kFitUsage, kFitHelp)) return 0;
  FitOptions options;
  options.learn_noise = args.flag("--learn-noise");
  options.starts = args.integer("--starts", options.starts);
  if (options.starts < 1 || options.starts > 1000)
    throw UsageError("--starts: expected an integer in [1, 1000], got " + std::to_string(options.starts));
  const int seed = args.integer("--seed", static_cast<int>(options.seed));
  if (seed < 0) throw UsageError("--seed: expected an integer >= 0, got " + std::to_string(seed));
  options.seed = static_cast<std::uint64_t>(seed);
  const auto files = args.positionals(1, 1);
  const GaussianProcess gp = load_model(files[0]);
  if (gp.size() < 2) throw InputError(files[0] + ": gp.X: expected at least 2 samples to fit, got " + std::to_string(gp.size()));
  const FitResult fit = fit_hyperparameters(gp, options);
  if (!fit.success) {
    std::cerr << "floe gp fit: no start reached a finite log marginal likelihood\n";
    return 1;
  }
  floe::core::JsonWriter json;
  json.begin_object();
  json.field("signal_std", fit.hyper.signal_std);
  json.key("lengthscales").begin_array();
  for (int a = 0; a < 3; ++a) json.value(fit.hyper.lengthscales[a]);
  json.end_array();
  json.field("noise_std", fit.hyper.noise_std);
  json.field("log_marginal_likelihood", fit.log_marginal_likelihood);
  json.field("iterations", fit.iterations);
  json.end_object();
  std::cout << json.str() << "\n";
  return 0;
}

int run_loglik(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, kLoglikUsage);
  if (help(args, kLoglikUsage, kLoglikHelp)) return 0;
  const auto files = args.positionals(1, 1);
  const GaussianProcess gp = load_model(files[0]);
  std::printf("%.17g\n", gp.log_marginal_likelihood());
  return std::fflush(stdout) == 0 ? 0 : 1;
}

int run_gp(const std::vector<std::string>& args) {
  if (args.empty()) throw UsageError("expected a subcommand (predict, fit, loglik)\nusage: " + std::string(kGpUsage));
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "predict") return run_predict(rest);
  if (args[0] == "fit") return run_fit(rest);
  if (args[0] == "loglik") return run_loglik(rest);
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << "usage: " << kGpUsage << "\n\nsubcommands:\n"
              << "  predict   posterior mean and variance (and gradients) at the points of a CSV\n"
              << "  fit       learn the hyperparameters by maximum marginal likelihood\n"
              << "  loglik    log marginal likelihood of the model file\n";
    return 0;
  }
  throw UsageError("'" + args[0] + "': expected a subcommand predict, fit or loglik\nusage: " + std::string(kGpUsage));
}

}  // namespace

FLOE_COMMAND("gp", "GP spatial model: predict at points, fit hyperparameters, log likelihood", run_gp);
