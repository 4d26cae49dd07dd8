#include "floe/world/ice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "floe/core/csv.hpp"
#include "floe/core/error.hpp"
#include "grid_detail.hpp"

namespace floe::world {

namespace {

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);  // messages: short, like the config errors
  return buf;
}

// One axis of a CSV grid: origin, spacing and node count. On a full grid
// every lattice value occurs equally often (once per node of the other
// axis), so the lattice is read from the values that occur more than half as
// often as the most frequent one: a stray value then cannot distort the
// spacing and is reported on its own line.
struct Axis {
  double origin = 0, spacing = 1;
  int count = 0;
};

Axis axis_from_values(std::vector<double> values, const std::string& file, const std::string& column) {
  std::sort(values.begin(), values.end());
  // Group values equal up to rounding (1e-9 of the extent).
  const double merge = 1e-9 * (values.back() - values.front());
  std::vector<std::pair<double, int>> groups;  // (first value, occurrences)
  for (double v : values) {
    if (groups.empty() || v - groups.back().first > merge)
      groups.emplace_back(v, 1);
    else
      ++groups.back().second;
  }
  if (groups.size() < 2)
    throw core::InputError(file + ": column '" + column + "': expected at least 2 distinct values (a grid), got " +
                           std::to_string(groups.size()));
  int most = 0;
  for (const auto& g : groups) most = std::max(most, g.second);
  std::vector<double> lattice;
  for (const auto& g : groups)
    if (2 * g.second > most) lattice.push_back(g.first);
  if (lattice.size() < 2) lattice = {groups.front().first, groups.back().first};
  std::vector<double> gaps;
  for (std::size_t i = 1; i < lattice.size(); ++i) gaps.push_back(lattice[i] - lattice[i - 1]);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
  Axis a;
  a.origin = lattice.front();
  a.spacing = gaps[gaps.size() / 2];
  a.count = static_cast<int>(std::lround((lattice.back() - lattice.front()) / a.spacing)) + 1;
  return a;
}

// Lattice index of v on the axis, or -1 when v is off the lattice.
int lattice_index(const Axis& a, double v) {
  const double k = std::round((v - a.origin) / a.spacing);
  if (std::abs(v - (a.origin + k * a.spacing)) > 1e-6 * a.spacing) return -1;
  if (k < 0 || k >= a.count) return -1;
  return static_cast<int>(k);
}

}  // namespace

IceCanopy::IceCanopy() = default;

IceCanopy::IceCanopy(double x0, double y0, double dx, double dy, int nx, int ny, std::vector<double> drafts)
    : x0_(x0), y0_(y0), dx_(dx), dy_(dy), nx_(nx), ny_(ny), drafts_(std::move(drafts)) {
  if (nx < 1 || ny < 1 || !(dx > 0) || !(dy > 0) || !std::isfinite(x0) || !std::isfinite(y0))
    throw std::invalid_argument("IceCanopy: need nx, ny >= 1 and dx, dy > 0");
  if (drafts_.size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny))
    throw std::invalid_argument("IceCanopy: drafts has " + std::to_string(drafts_.size()) + " values, expected nx*ny = " +
                                std::to_string(static_cast<std::size_t>(nx) * ny));
  for (double d : drafts_)
    if (!std::isfinite(d) || d < 0) throw std::invalid_argument("IceCanopy: drafts must be finite and >= 0");
}

IceCanopy IceCanopy::flat(const MissionBox& box, double spacing_m, double draft_m) {
  const int nx = detail::nodes_to_cover(box.min.x(), box.max.x(), spacing_m);
  const int ny = detail::nodes_to_cover(box.min.y(), box.max.y(), spacing_m);
  return IceCanopy(box.min.x(), box.min.y(), spacing_m, spacing_m, nx, ny,
                   std::vector<double>(static_cast<std::size_t>(nx) * ny, draft_m));
}

IceCanopy IceCanopy::generate_fractal(const FractalIceParams& params, const MissionBox& box, double spacing_m,
                                      std::uint64_t seed) {
  FractalField f = generate_fractal_field(params, box, spacing_m, seed);
  for (double& h : f.height) h = std::max(h, 0.0);
  return IceCanopy(f.x0, f.y0, f.dx, f.dy, f.nx, f.ny, std::move(f.height));
}

double IceCanopy::draft(double x_m, double y_m) const {
  return detail::bilinear(drafts_, x0_, y0_, dx_, dy_, nx_, ny_, x_m, y_m);
}

double IceCanopy::min_draft() const { return *std::min_element(drafts_.begin(), drafts_.end()); }
double IceCanopy::max_draft() const { return *std::max_element(drafts_.begin(), drafts_.end()); }
double IceCanopy::mean_draft() const {
  return std::accumulate(drafts_.begin(), drafts_.end(), 0.0) / static_cast<double>(drafts_.size());
}

IceCanopy IceCanopy::parse_csv(const std::string& text, const std::string& name) {
  const core::CsvTable table = core::parse_numeric_csv(text, name, {"x", "y", "draft"});
  const std::size_t cx = table.column("x"), cy = table.column("y"), cd = table.column("draft");
  if (table.rows.empty()) throw core::InputError(name + ": expected grid rows after the header, got none");
  const Axis ax = axis_from_values(table.values("x"), name, "x");
  const Axis ay = axis_from_values(table.values("y"), name, "y");
  const std::size_t n = static_cast<std::size_t>(ax.count) * static_cast<std::size_t>(ay.count);
  std::vector<double> drafts(n, 0.0);
  std::vector<int> line_of(n, 0);
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    const std::string where = name + ":" + std::to_string(table.lines[r]) + ": ";
    const int i = lattice_index(ax, row[cx]);
    if (i < 0)
      throw core::InputError(where + "column 'x': expected a value on the grid x = " + number_text(ax.origin) +
                             " + k*" + number_text(ax.spacing) + ", got '" + number_text(row[cx]) + "'");
    const int j = lattice_index(ay, row[cy]);
    if (j < 0)
      throw core::InputError(where + "column 'y': expected a value on the grid y = " + number_text(ay.origin) +
                             " + k*" + number_text(ay.spacing) + ", got '" + number_text(row[cy]) + "'");
    if (row[cd] < 0)
      throw core::InputError(where + "column 'draft': expected a number >= 0, got '" + number_text(row[cd]) + "'");
    const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(ax.count) * j;
    if (line_of[k] != 0)
      throw core::InputError(where + "expected each grid node once, got node (" + number_text(row[cx]) + ", " +
                             number_text(row[cy]) + ") again (first at line " + std::to_string(line_of[k]) + ")");
    line_of[k] = table.lines[r];
    drafts[k] = row[cd];
  }
  for (std::size_t k = 0; k < n; ++k)
    if (line_of[k] == 0) {
      const double x = ax.origin + static_cast<double>(k % ax.count) * ax.spacing;
      const double y = ay.origin + static_cast<double>(k / ax.count) * ay.spacing;
      throw core::InputError(name + ": expected a full " + std::to_string(ax.count) + " x " + std::to_string(ay.count) +
                             " grid, got no row for node (" + number_text(x) + ", " + number_text(y) + ")");
    }
  return IceCanopy(ax.origin, ay.origin, ax.spacing, ay.spacing, ax.count, ay.count, std::move(drafts));
}

IceCanopy IceCanopy::load_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw core::InputError(path + ": cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_csv(buffer.str(), path);
}

std::string IceCanopy::to_csv() const {
  std::string out = "x,y,draft\n";
  out.reserve(out.size() + drafts_.size() * 60);
  char buf[96];
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g\n", x0_ + i * dx_, y0_ + j * dy_, node(i, j));
      out += buf;
    }
  return out;
}

void IceCanopy::save_csv(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw core::InputError(path + ": cannot write the file");
  out << to_csv();
  if (!out) throw core::InputError(path + ": cannot write the file");
}

}  // namespace floe::world
