// Statistics of the fractal ice generator over many seeds (the paper's box,
// 2 m grid). The generator is documented at FractalIceParams (ice.hpp).
//
// Measures, each averaged over the seeds, on the UNCLAMPED heights (the
// clamp at 0 biases the mean up by construction):
//   mean      the map mean; E = h0 because every random term is zero-mean
//             and bilinear interpolation preserves expectations;
//   spread    the map's standard deviation of h;
//   roughness variation: the map is cut into 20 m x 20 m windows (10 x 10
//             nodes), a least-squares plane is removed in each, the RMS
//             residual is the window's local roughness; the coefficient of
//             variation (std / mean) of the local roughness across windows
//             measures how much the roughness itself varies, which rr drives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "floe/world/ice.hpp"

using floe::world::FractalField;
using floe::world::FractalIceParams;
using floe::world::MissionBox;

namespace {

struct MapStats {
  double mean = 0, sd = 0, roughness_cv = 0, roughness_field_sd = 0;
  double clamped_mean = 0, open_fraction = 0;  // of max(h, 0), and of h <= 0
};

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

double local_roughness_cv(const FractalField& f, int w) {
  std::vector<double> rho;
  for (int j0 = 0; j0 + w <= f.ny; j0 += w)
    for (int i0 = 0; i0 + w <= f.nx; i0 += w) {
      double si = 0, sj = 0, sh = 0;
      const int n = w * w;
      for (int j = j0; j < j0 + w; ++j)
        for (int i = i0; i < i0 + w; ++i) {
          si += i;
          sj += j;
          sh += f.height[i + f.nx * j];
        }
      si /= n;
      sj /= n;
      sh /= n;
      // On a square window the centred i, j columns are orthogonal, so the
      // plane's slopes are independent 1-D regressions.
      double sii = 0, sjj = 0, sih = 0, sjh = 0;
      for (int j = j0; j < j0 + w; ++j)
        for (int i = i0; i < i0 + w; ++i) {
          const double di = i - si, dj = j - sj, dh = f.height[i + f.nx * j] - sh;
          sii += di * di;
          sjj += dj * dj;
          sih += di * dh;
          sjh += dj * dh;
        }
      const double b = sih / sii, c = sjh / sjj;
      double r = 0;
      for (int j = j0; j < j0 + w; ++j)
        for (int i = i0; i < i0 + w; ++i) {
          const double e = f.height[i + f.nx * j] - sh - b * (i - si) - c * (j - sj);
          r += e * e;
        }
      rho.push_back(std::sqrt(r / n));
    }
  return sd_of(rho) / mean_of(rho);
}

// Per-seed statistics for seeds 1000 .. 1000+n-1, and the per-seed means.
MapStats average_stats(const FractalIceParams& p, int n, std::vector<double>* means = nullptr) {
  MapStats avg;
  for (int s = 0; s < n; ++s) {
    const FractalField f = floe::world::generate_fractal_field(p, MissionBox{}, 2.0, 1000 + s);
    const double m = mean_of(f.height);
    if (means) means->push_back(m);
    avg.mean += m / n;
    avg.sd += sd_of(f.height) / n;
    double clamped = 0, open = 0;
    for (double h : f.height) {
      clamped += std::max(h, 0.0);
      open += h <= 0.0;
    }
    avg.clamped_mean += clamped / static_cast<double>(f.height.size()) / n;
    avg.open_fraction += open / static_cast<double>(f.height.size()) / n;
    avg.roughness_cv += local_roughness_cv(f, 10) / n;
    avg.roughness_field_sd += sd_of(f.roughness) / n;
  }
  return avg;
}

constexpr int kSeeds = 60;

}  // namespace

TEST(TerrainStats, MeanIsH0) {
  for (double h0 : {2.0, 5.0}) {
    FractalIceParams p;
    p.h0 = h0;
    std::vector<double> means;
    const int seeds = 200;
    const MapStats s = average_stats(p, seeds, &means);
    // Tolerance: 4 standard errors of the mean of the per-seed map means
    // (the map means scatter by about 0.6 m: the 16 seed nodes dominate).
    const double se = sd_of(means) / std::sqrt(static_cast<double>(seeds));
    std::printf("h0 = %.1f: mean of map means %.4f m, standard error %.4f m, clamped mean %.4f m, %.1f %% open water\n",
                h0, s.mean, se, s.clamped_mean, 100.0 * s.open_fraction);
    EXPECT_NEAR(s.mean, h0, 4.0 * se);
    EXPECT_LT(se, 0.2);  // the tolerance itself is meaningful
  }
}

TEST(TerrainStats, SpreadGrowsWithR0) {
  double previous = 0.0;
  for (double r0 : {0.5, 1.0, 2.0, 4.0}) {
    FractalIceParams p;
    p.r0 = r0;
    const MapStats s = average_stats(p, kSeeds);
    std::printf("r0 = %.1f (rr = 2): std of draft %.3f m\n", r0, s.sd);
    EXPECT_GT(s.sd, 1.1 * previous);  // the rr-driven fine relief keeps a floor at small r0
    previous = s.sd;
  }
}

TEST(TerrainStats, RoughnessVariationGrowsWithRr) {
  double previous_cv = 0.0, previous_field = -1.0;
  for (double rr : {0.0, 1.0, 2.0, 4.0}) {
    FractalIceParams p;
    p.rr = rr;
    const MapStats s = average_stats(p, kSeeds);
    std::printf("rr = %.1f (r0 = 2): local-roughness CV %.3f, std of the roughness field %.3f m\n", rr,
                s.roughness_cv, s.roughness_field_sd);
    EXPECT_GT(s.roughness_cv, 1.05 * previous_cv);
    EXPECT_GT(s.roughness_field_sd, previous_field + 0.3);
    previous_cv = s.roughness_cv;
    previous_field = s.roughness_field_sd;
  }
}

TEST(TerrainStats, ClampOnlyRaisesTheMean) {
  // The canopy is max(h, 0) of the same field, node by node.
  const FractalIceParams p;
  const FractalField f = floe::world::generate_fractal_field(p, MissionBox{}, 2.0, 9);
  const auto ice = floe::world::IceCanopy::generate_fractal(p, MissionBox{}, 2.0, 9);
  ASSERT_EQ(f.height.size(), ice.drafts().size());
  for (std::size_t i = 0; i < f.height.size(); ++i) EXPECT_EQ(ice.drafts()[i], std::max(f.height[i], 0.0));
}
