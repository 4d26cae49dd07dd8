// floe science: the survey products of one run folder (report/science.hpp)
// from its final GP model, written as a `science` JSON block and grid CSVs.
//
// The final model is the planners' view: the run's GP_MODEL messages replayed
// through a replica (runtime/gp_link.hpp), so its samples, merges and
// hyperparameters (the fitted ones when gp.fit is enabled) are exactly those
// of floe-gp at the end of the run. A folder whose log has no GP_MODEL
// message falls back to samples.csv and the config's gp block.
#include <floe_msgs/gp_model_t.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "command.hpp"
#include "science_run.hpp"
#include "floe/core/args.hpp"
#include "floe/core/config.hpp"
#include "floe/core/csv.hpp"
#include "floe/core/json.hpp"
#include "floe/gp/config.hpp"
#include "floe/report/science.hpp"
#include "floe/runtime/gp_link.hpp"
#include "floe/runtime/log.hpp"
#include "floe/world/world.hpp"

namespace {

namespace fs = std::filesystem;
using floe::core::InputError;
using floe::core::UsageError;

const char* const kUsage =
    "floe science RUN_DIR [--level L] [--grid NX,NY,NZ] [--draws N] [--seed S] [--max-cells M] [--max-rank R]\n"
    "                    [--out FILE] [--no-truth]";

struct RunInputs {
  floe::world::WorldConfig world;
  bool have_world = false;
  floe::gp::GpConfig gp;
  double level = 1.0;
};

RunInputs read_config(const fs::path& dir) {
  RunInputs in;
  const fs::path cfg = dir / "config.yaml";
  if (!fs::exists(cfg)) throw InputError(cfg.string() + ": expected the run's config.yaml, got none");
  const auto doc = floe::core::ConfigDocument::load_file(cfg.string());
  if (doc.reader().has("report")) {
    auto r = doc.section("report");
    r.optional("hotspot_level", in.level, floe::core::Check<double>{});
  }
  if (doc.reader().has("world")) {
    floe::world::load_world_config(doc.section("world"), in.world);
    in.have_world = true;
  }
  if (doc.reader().has("gp")) floe::gp::load_gp_config(doc.section("gp"), in.gp);
  return in;
}

Eigen::Vector3i parse_grid(const std::string& text) {
  Eigen::Vector3i cells;
  std::stringstream ss(text);
  std::string item;
  int a = 0;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (a >= 3 || used != item.size() || v < 1) a = 4;
    if (a < 3) cells[a] = v;
    ++a;
  }
  if (a != 3) throw UsageError("--grid: expected three positive integers NX,NY,NZ, got '" + text + "'");
  return cells;
}

// The final model and where it came from.
std::optional<floe::gp::GaussianProcess> replay_log(const fs::path& log, const floe::gp::GpOptions& options,
                                                    std::size_t& messages) {
  floe::runtime::GpReplica replica(options);
  messages = 0;
  floe::runtime::for_each_log_record(log.string(), [&](const floe::runtime::LogRecord& r) {
    if (r.channel != "GP_MODEL") return;
    floe_msgs::gp_model_t m;
    if (!floe::runtime::decode_record(r, m)) return;
    ++messages;
    replica.apply(m);
  });
  if (!replica.ready()) return std::nullopt;
  return replica.model();
}

floe::gp::GaussianProcess from_samples(const fs::path& csv, const floe::gp::GpConfig& config) {
  const floe::core::CsvTable t = floe::core::read_numeric_csv(csv.string(), {"x", "y", "z", "value"});
  floe::gp::GaussianProcess gp = floe::gp::make_gp(config);
  const std::size_t cx = t.column("x"), cy = t.column("y"), cz = t.column("z"), cv = t.column("value");
  std::uint64_t id = 1;
  for (const auto& row : t.rows) gp.add(id++, {row[cx], row[cy], row[cz]}, row[cv]);
  return gp;
}

}  // namespace

namespace floe::app {

void write_science_products(const std::string& run_dir, floe::report::ScienceOptions options,
                            const std::optional<double>& level, const std::string& out_json, bool with_truth,
                            bool print) {
  const fs::path dir = run_dir;
  const RunInputs in = read_config(dir);
  options.level = level.value_or(in.level);
  floe::report::validate(options);
  const fs::path out = out_json.empty() ? dir / "science.json" : fs::path(out_json);
  const fs::path out_dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(out_dir)) throw UsageError("--out: expected a file in an existing folder, got " + out.string());

  std::string source;
  std::optional<floe::gp::GaussianProcess> gp;
  std::size_t messages = 0;
  const fs::path log = dir / "run.lcmlog";
  if (fs::exists(log)) {
    gp = replay_log(log, in.gp.options, messages);
    if (gp) source = "run.lcmlog GP_MODEL replay (" + std::to_string(messages) + " messages)";
  }
  if (!gp) {
    const fs::path csv = dir / "samples.csv";
    if (!fs::exists(csv))
      throw InputError(dir.string() + ": expected run.lcmlog with GP_MODEL messages or samples.csv, got neither");
    gp = from_samples(csv, in.gp);
    source = "samples.csv with the config's gp hyperparameters";
  }

  const floe::report::ScienceResult res = floe::report::compute_science(*gp, in.world.box, options);
  std::optional<floe::report::ScienceTruth> truth;
  std::optional<floe::report::TruthMetrics> metrics;
  if (in.have_world && with_truth) {
    truth = floe::report::truth_from_field(floe::world::ChlaField(in.world.chla_blobs), in.world.box, res.grid);
    metrics = floe::report::compare_with_truth(res, *truth);
  }

  floe::core::JsonWriter w(true);
  w.begin_object();
  w.field("run", dir.string());
  w.field("model_source", source);
  floe::report::write_science_json(w, res, metrics ? &*metrics : nullptr);
  w.end_object();
  std::ofstream f(out);
  f << w.str() << "\n";
  if (!f) throw std::runtime_error(out.string() + ": cannot write");
  floe::report::write_science_csvs(out_dir.string(), res, truth ? &*truth : nullptr);

  if (!print) return;
  const auto& e = res.estimates;
  std::printf("model: %zu samples, sigma %.4g, l [%.4g, %.4g, %.4g] m, sigma_n %.4g (%s)\n", res.samples,
              res.hyper.signal_std, res.hyper.lengthscales[0], res.hyper.lengthscales[1], res.hyper.lengthscales[2],
              res.hyper.noise_std, source.c_str());
  std::printf("volume >= %.3g mg/m^3: %.4g m^3 [%.4g, %.4g] (90 %%)\n", options.level, e.volume_mean_m3, e.volume_lo_m3,
              e.volume_hi_m3);
  std::printf("inventory: %.6g +- %.3g mg\n", e.inventory_mg, e.inventory_sd_mg);
  std::printf("peak: %.4g mg/m^3 at [%.1f, %.1f, %.2f] m (draws: radius90 %.2f m)\n", e.peak_value, e.peak_position[0],
              e.peak_position[1], e.peak_position[2], e.peak_draw_radius_90_m);
  if (metrics)
    std::printf("truth: coverage95 box %.3f hotspot %.3f, MSSE %.3g, confidently wrong %.4f, IoU %.3f, peak error %.2f m, "
                "volume %+.1f %%, inventory %+.2f %% (z %.2f)\n",
                metrics->coverage95_box, metrics->coverage95_hotspot, metrics->msse, metrics->confidently_wrong,
                metrics->iou, metrics->peak_location_error_m, 100 * metrics->volume_error_rel,
                100 * metrics->inventory_error_rel, metrics->inventory_z);
  std::printf("wrote %s, %s, %s\n", out.string().c_str(), (out_dir / "science_map.csv").string().c_str(),
              (out_dir / "science_column.csv").string().c_str());
}

}  // namespace floe::app

namespace {

int run_science(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, kUsage);
  if (args.help_requested()) {
    std::cout
        << "usage: " << kUsage << "\n\n"
        << "Survey products of a run's final GP map (the planners' model, rebuilt from the GP_MODEL\n"
        << "messages of RUN_DIR/run.lcmlog; without them from samples.csv and the config's gp block):\n"
        << "bloom volume above the hotspot level with a 90 % interval (joint posterior draws), total\n"
        << "Chla inventory with its sd (closed form), depth-integrated map, peak position, depth and\n"
        << "value with their spread over the draws, exceedance probability map; and, when the run's\n"
        << "config has the simulated world, the same against its true Chla field (95 % coverage,\n"
        << "MSSE, NLPD, confidently wrong share, IoU/F1, peak/volume/inventory errors).\n\n"
        << "  --level L        hotspot level, mg/m^3 (default: the config's report.hotspot_level, 1.0)\n"
        << "  --grid NX,NY,NZ  cells over the mission box (default 60,60,30: 5 x 5 x 1 m on 300 x 300 x 30)\n"
        << "  --draws N        joint posterior draws (default 1000)\n"
        << "  --seed S         seed of the draws (default 1; same seed, same numbers)\n"
        << "  --max-cells M    cells drawn jointly, the most uncertain first (default 20000); the bound on\n"
        << "                   the volume error this cap can cause is in volume.truncation_bound_m3\n"
        << "  --max-rank R     rank cap of the covariance factor (default 500); what it leaves out is\n"
        << "                   in draws.residual_variance_share\n"
        << "  --out FILE       the JSON {\"science\": {...}} (default RUN_DIR/science.json); the grids\n"
        << "                   science_map.csv (x,y,z,mean,sd,p_exceed[,true]) and science_column.csv\n"
        << "                   (x,y,column_mg_m2,column_sd_mg_m2[,true_column_mg_m2]) go next to it\n"
        << "  --no-truth       leave out the comparison with the simulated field\n";
    return 0;
  }
  floe::report::ScienceOptions options;
  const auto level = args.option("--level");
  const auto grid = args.option("--grid");
  options.draws = args.integer("--draws", options.draws);
  const int seed = args.integer("--seed", 1);
  if (seed < 0) throw UsageError("--seed: expected an integer >= 0, got " + std::to_string(seed));
  options.seed = static_cast<std::uint64_t>(seed);
  const int max_cells = args.integer("--max-cells", static_cast<int>(options.max_joint_cells));
  const int max_rank = args.integer("--max-rank", static_cast<int>(options.max_rank));
  if (max_cells < 1) throw UsageError("--max-cells: expected a positive integer, got " + std::to_string(max_cells));
  if (max_rank < 1) throw UsageError("--max-rank: expected a positive integer, got " + std::to_string(max_rank));
  options.max_joint_cells = static_cast<std::size_t>(max_cells);
  options.max_rank = static_cast<std::size_t>(max_rank);
  const auto out_opt = args.option("--out");
  const bool no_truth = args.flag("--no-truth");
  const fs::path dir = args.positionals(1, 1)[0];
  if (!fs::is_directory(dir)) throw UsageError(dir.string() + ": expected a run folder, got no such directory");

  std::optional<double> level_value;
  if (level) {
    std::size_t used = 0;
    double v = NAN;
    try {
      v = std::stod(*level, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != level->size() || !std::isfinite(v)) throw UsageError("--level: expected a number (mg/m^3), got '" + *level + "'");
    level_value = v;
  }
  if (grid) options.cells = parse_grid(*grid);
  floe::app::write_science_products(dir.string(), options, level_value, out_opt.value_or(""), !no_truth, true);
  return 0;
}

}  // namespace

FLOE_COMMAND("science", "survey products of a run's GP map: bloom volume, inventory, peak, exceedance", run_science);
