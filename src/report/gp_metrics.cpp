#include "floe/report/gp_metrics.hpp"

#include "floe/report/science.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "floe/runtime/gp_link.hpp"

namespace floe::report {

GridError map_error(const floe::gp::GaussianProcess& gp, const floe::world::ChlaField& truth,
                    const floe::world::MissionBox& box, const Eigen::Vector3d& spacing, double hotspot_level) {
  Eigen::Vector3i counts;
  for (int a = 0; a < 3; ++a)
    counts[a] = 1 + static_cast<int>(std::floor((box.max[a] - box.min[a]) / spacing[a] + 1e-9));
  // One batch per horizontal slice keeps the workspace small.
  const Eigen::Index per_slice = static_cast<Eigen::Index>(counts[0]) * counts[1];
  Eigen::Matrix3Xd points(3, per_slice);
  std::vector<floe::gp::PointPrediction> pred;
  double sum = 0, sum_hot = 0;
  std::size_t n = 0, n_hot = 0;
  for (int k = 0; k < counts[2]; ++k) {
    Eigen::Index c = 0;
    for (int j = 0; j < counts[1]; ++j)
      for (int i = 0; i < counts[0]; ++i)
        points.col(c++) = box.min + Eigen::Vector3d(i * spacing[0], j * spacing[1], k * spacing[2]);
    gp.predict_batch(points, floe::gp::Derivatives::None, pred);
    for (Eigen::Index p = 0; p < per_slice; ++p) {
      const double t = truth.value(points.col(p));
      const double e = pred[static_cast<std::size_t>(p)].mean - t;
      sum += e * e;
      ++n;
      if (t >= hotspot_level) {
        sum_hot += e * e;
        ++n_hot;
      }
    }
  }
  GridError g;
  g.points = n;
  g.hotspot_points = n_hot;
  g.rmse_box = n ? std::sqrt(sum / static_cast<double>(n)) : NAN;
  g.rmse_hotspot = n_hot ? std::sqrt(sum_hot / static_cast<double>(n_hot)) : NAN;
  return g;
}

void write_gp_metrics(floe::core::JsonWriter& w, const std::vector<floe_msgs::gp_model_t>& messages,
                      const floe::gp::GpOptions& options, const floe::world::ChlaField& truth,
                      const floe::world::MissionBox& box, double hotspot_level, const std::string& run_dir) {
  floe::runtime::GpReplica replica(options);
  std::ofstream csv(std::filesystem::path(run_dir) / "gp_rmse.csv");
  csv << "t,samples,rmse_box,rmse_hotspot\n";
  const Eigen::Vector3d coarse(10, 10, 2), fine(5, 5, 1);
  std::size_t out_of_sync = 0;
  for (const auto& m : messages) {
    if (!replica.apply(m)) ++out_of_sync;
    if (m.kind != floe_msgs::gp_model_t::SNAPSHOT || !replica.ready()) continue;
    const GridError e = map_error(replica.model(), truth, box, coarse, hotspot_level);
    char line[128];
    std::snprintf(line, sizeof line, "%.3f,%zu,%.9g,%.9g\n", static_cast<double>(m.utime) * 1e-6,
                  replica.model().size(), e.rmse_box, e.rmse_hotspot);
    csv << line;
  }
  w.key("gp").begin_object();
  if (replica.ready()) {
    const auto& gp = replica.model();
    const GridError e = map_error(gp, truth, box, fine, hotspot_level);
    w.field("samples_in_model", gp.size());
    w.field("version", static_cast<std::int64_t>(gp.version()));
    w.field("rmse_box_end", e.rmse_box);
    w.field("rmse_hotspot_end", e.rmse_hotspot);
    w.field("grid_points", e.points).field("hotspot_points", e.hotspot_points);
    w.field("grid_spacing_m", std::vector<double>{fine[0], fine[1], fine[2]});
    const auto& s = gp.statistics();
    w.key("statistics").begin_object();
    w.field("added", static_cast<std::int64_t>(s.added)).field("removed", static_cast<std::int64_t>(s.removed));
    w.field("merged", static_cast<std::int64_t>(s.merged)).field("skipped", static_cast<std::int64_t>(s.skipped));
    w.field("rejected_nonfinite", static_cast<std::int64_t>(s.rejected_nonfinite));
    w.field("rejected_outside_box", static_cast<std::int64_t>(s.rejected_outside_box));
    w.field("rejected_out_of_range", static_cast<std::int64_t>(s.rejected_out_of_range));
    w.field("jitter", s.jitter).field("min_pivot", s.min_pivot);
    w.end_object();
    // Final map on z-slices for the figures: gp_map_final.csv.
    std::ofstream map(std::filesystem::path(run_dir) / "gp_map_final.csv");
    map << "x,y,z,mean,variance,true\n";
    char row[160];
    for (const double z : {6.0, 8.0, 10.0, 12.0, 14.0})
      for (double y = box.min.y(); y <= box.max.y() + 1e-9; y += 5.0)
        for (double x = box.min.x(); x <= box.max.x() + 1e-9; x += 5.0) {
          const Eigen::Vector3d p(x, y, z);
          const auto pr = gp.predict(p, floe::gp::Derivatives::None);
          std::snprintf(row, sizeof row, "%g,%g,%g,%.6g,%.6g,%.6g\n", x, y, z, pr.mean, pr.variance, truth.value(p));
          map << row;
        }
    w.field("hyperparameters_lengthscales", std::vector<double>{gp.hyperparameters().lengthscales[0],
                                                                gp.hyperparameters().lengthscales[1],
                                                                gp.hyperparameters().lengthscales[2]});
  }
  w.field("messages", messages.size());
  w.field("replay_out_of_sync", out_of_sync);
  w.field("series", std::string("gp_rmse.csv (at every snapshot, 10 x 10 x 2 m grid)"));
  w.end_object();
  if (replica.ready()) {
    // The survey products of the final model (science.hpp), and the same
    // quantities against the simulated truth; maps in science_*.csv.
    ScienceOptions so;
    so.level = hotspot_level;
    const ScienceResult science = compute_science(replica.model(), box, so);
    const ScienceTruth reference = truth_from_field(truth, box, science.grid);
    const TruthMetrics against = compare_with_truth(science, reference);
    write_science_json(w, science, &against);
    write_science_csvs(run_dir, science, &reference);
  }
}

}  // namespace floe::report
