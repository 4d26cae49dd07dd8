#include <gtest/gtest.h>

#include <cmath>

#include "floe/core/csv.hpp"
#include "floe/core/json.hpp"

using floe::core::InputError;
using floe::core::parse_numeric_csv;

TEST(Csv, ReadsColumnsByName) {
  auto t = parse_numeric_csv("# comment\nt,rpm\n0,1000\n\n0.5, 1200\n", "in.csv", {"rpm", "t"});
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.values("rpm")[1], 1200.0);
  EXPECT_EQ(t.lines[1], 5);
}

TEST(Csv, BadCellNamesLineAndColumn) {
  try {
    parse_numeric_csv("t,rpm\n0,1000\n1,abc\n", "in.csv", {"t"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "in.csv:3: column 'rpm': expected a finite number, got 'abc'");
  }
  EXPECT_THROW(parse_numeric_csv("t,rpm\n0,nan\n", "in.csv", {}), InputError);
  EXPECT_THROW(parse_numeric_csv("t,rpm\n0\n", "in.csv", {}), InputError);
  EXPECT_THROW(parse_numeric_csv("t\n0\n", "in.csv", {"rpm"}), InputError);
}

TEST(Json, WritesNestedValuesWithFullPrecision) {
  floe::core::JsonWriter w;
  w.begin_object().field("a", 0.1).field("s", std::string("x\"y")).key("v");
  w.value(std::vector<double>{1.0, NAN});
  w.key("o").begin_object().end_object().field("b", true).end_object();
  EXPECT_EQ(w.str(), "{\"a\":0.10000000000000001,\"s\":\"x\\\"y\",\"v\":[1,null],\"o\":{},\"b\":true}");
}
