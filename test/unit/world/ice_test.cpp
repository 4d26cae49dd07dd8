// Ice canopy: grid lookup, drift, CSV format, generator determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "floe/core/error.hpp"
#include "floe/world/ice.hpp"
#include "test_util.hpp"

using floe::core::InputError;
using floe::world::FractalIceParams;
using floe::world::IceCanopy;
using floe::world::MissionBox;

namespace {

// t(x, y) = 1 + 0.05 x + 0.02 y + 0.001 x y is bilinear, so the grid
// interpolation must reproduce it exactly inside every cell.
double bilinear_surface(double x, double y) { return 1.0 + 0.05 * x + 0.02 * y + 0.001 * x * y; }

IceCanopy canopy_from(double (*f)(double, double), double x0, double y0, double dx, double dy, int nx, int ny) {
  std::vector<double> v;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) v.push_back(f(x0 + i * dx, y0 + j * dy));
  return IceCanopy(x0, y0, dx, dy, nx, ny, v);
}

std::string error_of_csv(const std::string& text) {
  try {
    IceCanopy::parse_csv(text, "ice.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(IceCanopy, DefaultIsOpenWater) {
  IceCanopy ice;
  EXPECT_EQ(ice.draft(0, 0), 0.0);
  EXPECT_EQ(ice.draft(-1e6, 123.0), 0.0);
}

TEST(IceCanopy, ExactAtNodesAndOnABilinearSurface) {
  const IceCanopy ice = canopy_from(bilinear_surface, 10.0, -20.0, 2.0, 3.0, 21, 15);
  for (int j = 0; j < ice.ny(); ++j)
    for (int i = 0; i < ice.nx(); ++i)
      EXPECT_DOUBLE_EQ(ice.draft(10.0 + 2.0 * i, -20.0 + 3.0 * j), bilinear_surface(10.0 + 2.0 * i, -20.0 + 3.0 * j));
  for (double x = 10.0; x <= 50.0; x += 0.37)
    for (double y = -20.0; y <= 22.0; y += 0.53) EXPECT_NEAR(ice.draft(x, y), bilinear_surface(x, y), 1e-12);
}

TEST(IceCanopy, LinearBetweenNodesOfAnArbitraryGrid) {
  // Drafts with no structure: along a grid line the lookup is the linear blend
  // of the two neighbouring nodes; inside a cell the bilinear blend of four.
  std::vector<double> v = {3.0, 0.5, 7.0, 2.0, 0.0, 4.0, 1.0, 6.0, 2.5, 9.0, 0.1, 5.0};
  const IceCanopy ice(0.0, 0.0, 2.0, 2.0, 4, 3, v);
  for (double s : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(ice.draft(2.0 + 2.0 * s, 2.0), (1 - s) * ice.node(1, 1) + s * ice.node(2, 1), 1e-14);
    EXPECT_NEAR(ice.draft(4.0, 2.0 * s), (1 - s) * ice.node(2, 0) + s * ice.node(2, 1), 1e-14);
  }
  const double s = 0.3, u = 0.8;
  EXPECT_NEAR(ice.draft(2.0 * (1 + s), 2.0 * u),
              (1 - s) * (1 - u) * ice.node(1, 0) + s * (1 - u) * ice.node(2, 0) + (1 - s) * u * ice.node(1, 1) +
                  s * u * ice.node(2, 1),
              1e-14);
}

TEST(IceCanopy, ClampedAtTheGridEdge) {
  const IceCanopy ice = canopy_from(bilinear_surface, 0.0, 0.0, 2.0, 2.0, 11, 11);
  EXPECT_DOUBLE_EQ(ice.draft(-50.0, 7.0), ice.draft(0.0, 7.0));
  EXPECT_DOUBLE_EQ(ice.draft(500.0, 7.0), ice.draft(20.0, 7.0));
  EXPECT_DOUBLE_EQ(ice.draft(500.0, -3.0), ice.node(10, 0));
  EXPECT_DOUBLE_EQ(ice.draft(500.0, 500.0), ice.node(10, 10));
}

TEST(IceCanopy, DriftShiftsTheField) {
  IceCanopy ice = canopy_from(bilinear_surface, 0.0, 0.0, 2.0, 2.0, 51, 51);
  ice.drift = {0.5, -0.2};
  const double t = 20.0;  // the field has moved by (10, -4) m
  EXPECT_NEAR(ice.draft_at(40.0, 30.0, t), ice.draft(30.0, 34.0), 1e-12);
  EXPECT_DOUBLE_EQ(ice.draft_at(40.0, 30.0, 0.0), ice.draft(40.0, 30.0));
}

TEST(IceCanopy, ConstructorRejectsBadGrids) {
  EXPECT_THROW(IceCanopy(0, 0, 1, 1, 2, 2, {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(IceCanopy(0, 0, 0, 1, 2, 2, {1, 2, 3, 4}), std::invalid_argument);
  EXPECT_THROW(IceCanopy(0, 0, 1, 1, 2, 2, {1, -2, 3, 4}), std::invalid_argument);
  EXPECT_THROW(IceCanopy(0, 0, 1, 1, 2, 2, {1, NAN, 3, 4}), std::invalid_argument);
}

TEST(IceCanopy, FlatCoversTheBox) {
  const IceCanopy ice = IceCanopy::flat(MissionBox{}, 2.0, 1.5);
  EXPECT_EQ(ice.nx(), 151);
  EXPECT_EQ(ice.ny(), 151);
  EXPECT_DOUBLE_EQ(ice.draft(123.4, 56.7), 1.5);
}

TEST(IceCanopy, CsvRoundTripIsExact) {
  const IceCanopy ice = IceCanopy::generate_fractal({}, MissionBox{}, 5.0, 3);
  const IceCanopy back = IceCanopy::parse_csv(ice.to_csv(), "mem.csv");
  EXPECT_EQ(back.nx(), ice.nx());
  EXPECT_EQ(back.ny(), ice.ny());
  EXPECT_EQ(back.x0(), ice.x0());
  EXPECT_EQ(back.dx(), ice.dx());
  EXPECT_EQ(back.drafts(), ice.drafts());

  const auto path = floe::world::test::temp_dir() / "ice.csv";
  ice.save_csv(path.string());
  EXPECT_EQ(IceCanopy::load_csv(path.string()).drafts(), ice.drafts());
}

TEST(IceCanopy, CsvRowsInAnyOrderAndExtraColumns) {
  const IceCanopy ice = IceCanopy::parse_csv(
      "# a 2 x 2 grid\n"
      "draft,y,x,note\n"
      "4,10,5,0\n"
      "1,0,0,0\n"
      "3,10,0,0\n"
      "2,0,5,0\n",
      "mem.csv");
  EXPECT_EQ(ice.nx(), 2);
  EXPECT_EQ(ice.ny(), 2);
  EXPECT_DOUBLE_EQ(ice.dx(), 5.0);
  EXPECT_DOUBLE_EQ(ice.dy(), 10.0);
  EXPECT_DOUBLE_EQ(ice.node(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(ice.node(0, 1), 3.0);
  EXPECT_DOUBLE_EQ(ice.draft(2.5, 5.0), 2.5);
}

TEST(IceCanopy, BadCsvNamesFileLineAndColumn) {
  const std::string head = "x,y,draft\n0,0,1\n2,0,1\n0,2,1\n";  // lines 1..4
  EXPECT_EQ(error_of_csv(head + "2,2,abc\n"), "ice.csv:5: column 'draft': expected a finite number, got 'abc'");
  EXPECT_EQ(error_of_csv(head + "2,2,-0.5\n"), "ice.csv:5: column 'draft': expected a number >= 0, got '-0.5'");
  EXPECT_EQ(error_of_csv(head + "2,2,1\n0,2,1\n"),
            "ice.csv:6: expected each grid node once, got node (0, 2) again (first at line 4)");
  EXPECT_EQ(error_of_csv(head), "ice.csv: expected a full 2 x 2 grid, got no row for node (2, 2)");
  EXPECT_EQ(error_of_csv("x,y,draft\n0,0,1\n2,0,1\n4,0,1\n0,2,1\n2,2,1\n4,2,1\n3.1,2,1\n"),
            "ice.csv:8: column 'x': expected a value on the grid x = 0 + k*2, got '3.1'");
  EXPECT_EQ(error_of_csv("x,draft\n0,1\n"), "ice.csv: header: expected a column 'y', got none");
  EXPECT_EQ(error_of_csv("x,y,draft\n0,0,1\n0,2,1\n"),
            "ice.csv: column 'x': expected at least 2 distinct values (a grid), got 1");
  EXPECT_EQ(error_of_csv("x,y,draft\n"), "ice.csv: expected grid rows after the header, got none");
  EXPECT_EQ(error_of_csv(head + "2,2\n"), "ice.csv:5: expected 3 columns, got 2");
  try {
    IceCanopy::load_csv("/nonexistent/ice.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/ice.csv: cannot read the file");
  }
}

TEST(FractalIce, SameSeedSameFieldDifferentSeedsDiffer) {
  const MissionBox box;
  const IceCanopy a = IceCanopy::generate_fractal({}, box, 2.0, 42);
  const IceCanopy b = IceCanopy::generate_fractal({}, box, 2.0, 42);
  const IceCanopy c = IceCanopy::generate_fractal({}, box, 2.0, 43);
  EXPECT_EQ(a.drafts(), b.drafts());
  ASSERT_EQ(a.drafts().size(), c.drafts().size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.drafts().size(); ++i) differ += a.drafts()[i] != c.drafts()[i];
  EXPECT_GT(differ, a.drafts().size() * 9 / 10);
}

TEST(FractalIce, CoversTheBoxAndIsNonNegative) {
  const IceCanopy ice = IceCanopy::generate_fractal({}, MissionBox{}, 2.0, 1);
  EXPECT_EQ(ice.nx(), 151);
  EXPECT_EQ(ice.ny(), 151);
  EXPECT_DOUBLE_EQ(ice.x0(), 0.0);
  EXPECT_DOUBLE_EQ(ice.dx(), 2.0);
  EXPECT_GE(ice.min_draft(), 0.0);
  EXPECT_GT(ice.max_draft(), 0.0);
}

TEST(FractalIce, ZeroRoughnessGivesFlatIce) {
  // r0 = rr = 0 removes every random term: the field is h0 exactly.
  FractalIceParams p;
  p.h0 = 3.0;
  p.r0 = 0.0;
  p.rr = 0.0;
  const IceCanopy ice = IceCanopy::generate_fractal(p, MissionBox{}, 2.0, 5);
  EXPECT_DOUBLE_EQ(ice.min_draft(), 3.0);
  EXPECT_DOUBLE_EQ(ice.max_draft(), 3.0);
}
