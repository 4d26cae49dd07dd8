// What the strict reader refuses before any loader sees a document: each
// class of garbage is one ConfigError line naming the file, the line and the
// key path (floe/core/config.hpp, floe/core/limits.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "floe/core/config.hpp"
#include "floe/core/csv.hpp"
#include "floe/core/input_text.hpp"
#include "floe/core/limits.hpp"

using floe::core::ConfigDocument;
using floe::core::ConfigError;

namespace {

// The error of loading `yaml` (empty when it loads).
std::string load_error(const std::string& yaml) {
  try {
    ConfigDocument::from_string(yaml, "run.yaml");
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  return "";
}

// The error of reading key `key` of section `pid` as a double (or an int).
template <class T>
std::string read_error(const std::string& yaml) {
  try {
    const auto doc = ConfigDocument::from_string(yaml, "run.yaml");
    T v{};
    doc.section("pid").required("kp", v);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StrictYaml, DuplicateKeysAtAnyDepth) {
  EXPECT_EQ(load_error("seed: 6\nseed: 7\n"),
            "run.yaml:2: seed: expected each key once in a map, got 'seed' again (first on line 1)");
  EXPECT_EQ(load_error("stp:\n  rate: 5\n  steps: 10\n  rate: 6\n"),
            "run.yaml:4: stp.rate: expected each key once in a map, got 'rate' again (first on line 2)");
  // Flow maps (JSON) and maps inside sequences.
  EXPECT_EQ(load_error("{\"kind\": \"stp\", \"kind\": \"ltp\"}"),
            "run.yaml:1: kind: expected each key once in a map, got 'kind' again (first on line 1)");
  EXPECT_EQ(load_error("a:\n  tasks: [{name: x, rate: 1, name: y}]\n"),
            "run.yaml:2: a.tasks[0].name: expected each key once in a map, got 'name' again (first on line 2)");
  // A quoted key is the same key.
  EXPECT_NE(load_error("a: 1\n\"a\": 2\n"), "");
  // The same key in two maps is fine.
  EXPECT_EQ(load_error("a: {x: 1}\nb: {x: 1}\n"), "");
}

TEST(StrictYaml, ExplicitNullIsNotTheDefault) {
  for (const std::string v : {"~", "null", "Null", ""})
    EXPECT_EQ(load_error("clock:\n  tick: " + v + "\n"),
              "run.yaml:2: clock.tick: expected a value, got null ('~', 'null' or nothing after the key)")
        << "'" << v << "'";
  EXPECT_EQ(load_error("x: [1, ~, 3]\n"), "run.yaml:1: x[1]: expected a value, got null ('~', 'null' or nothing after the key)");
  EXPECT_EQ(load_error("{\"initial_inputs\": null}"),
            "run.yaml:1: initial_inputs: expected a value, got null ('~', 'null' or nothing after the key)");
  // An empty document is an empty map (the loaders then ask for what they need).
  EXPECT_EQ(load_error("# nothing\n"), "");
  EXPECT_EQ(load_error("world: {}\n"), "");
}

TEST(StrictYaml, KeysAreStrings) {
  EXPECT_NE(load_error("? [a, b]\n: 1\n").find("expected a string key, got a sequence"), std::string::npos);
  EXPECT_NE(load_error("{[1, 2]: 3}").find("expected a string key"), std::string::npos);
  EXPECT_NE(load_error("~: 1\n").find("expected a string key, got null"), std::string::npos);
  EXPECT_NE(load_error("a: &k b\n*k : 2\n").find("expected a string key, got an alias"), std::string::npos);
}

TEST(StrictYaml, AliasesAreBounded) {
  // Ten lines that expand to 10^10 nodes.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 10; ++i) {
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int j = 0; j < 10; ++j) bomb += (j ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  EXPECT_NE(load_error(bomb).find("expected at most " + std::to_string(floe::core::limits::kMaxDocumentNodes) +
                                  " nodes (aliases expanded)"),
            std::string::npos)
      << load_error(bomb);
  EXPECT_NE(load_error("a: &r [*r]\n"), "");
  // Aliases themselves are legal.
  EXPECT_EQ(load_error("p: &p [1, 2, 3]\nq: *p\n"), "");
}

TEST(StrictYaml, NestingAndDocuments) {
  const std::string deep = std::string(100, '[') + "1" + std::string(100, ']');
  EXPECT_EQ(load_error("a: " + deep + "\n"),
            "run.yaml:1: a[0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0]"
            "[0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0]: "
            "expected at most 64 nested maps and sequences, got deeper nesting");
  EXPECT_NE(load_error(std::string(200000, '[')), "");  // no stack overflow
  EXPECT_EQ(load_error("a: 1\n---\nb: 2\n"), "run.yaml:2: (top level): expected one YAML document, got a second document ('---')");
  // A syntax error further down wins over a null it makes first.
  EXPECT_NE(load_error("a: 1\nb: [1, 2\n").find("YAML syntax error"), std::string::npos);
}

TEST(StrictYaml, NumbersAreDecimalFromPlainScalars) {
  EXPECT_EQ(read_error<double>("pid: {kp: 2.5e-1}"), "");
  EXPECT_EQ(read_error<double>("pid: {kp: .5}"), "");
  EXPECT_EQ(read_error<double>("pid: {kp: 0x10}"), "run.yaml: pid.kp: expected a finite number, got '0x10'");
  EXPECT_EQ(read_error<int>("pid: {kp: 0x10}"), "run.yaml: pid.kp: expected an integer, got '0x10'");
  EXPECT_EQ(read_error<int>("pid: {kp: 010}"), "run.yaml: pid.kp: expected an integer, got '010'");
  EXPECT_EQ(read_error<int>("pid: {kp: 0o10}"), "run.yaml: pid.kp: expected an integer, got '0o10'");
  EXPECT_EQ(read_error<double>("pid: {kp: .inf}"), "run.yaml: pid.kp: expected a finite number, got '.inf'");
  EXPECT_EQ(read_error<double>("pid: {kp: 1e400}"), "run.yaml: pid.kp: expected a finite number, got '1e400'");
  EXPECT_EQ(read_error<double>("pid: {kp: \"2.5\"}"),
            "run.yaml: pid.kp: expected a finite number, got the quoted string '2.5'");
  EXPECT_EQ(read_error<double>("pid: {kp: !!str 2}"), "run.yaml: pid.kp: expected a finite number, got '2'");
  EXPECT_EQ(read_error<bool>("pid: {kp: \"true\"}"), "run.yaml: pid.kp: expected true or false, got the quoted string 'true'");
  EXPECT_EQ(read_error<bool>("pid: {kp: yes}"), "run.yaml: pid.kp: expected true or false, got 'yes'");
}

TEST(StrictYaml, OverridesAreCheckedToo) {
  auto doc = ConfigDocument::from_string("seed: 1\n", "run.yaml");
  for (const std::string bad : {"seed=~", "seed=", "seed={a: 1, a: 2}", "seed=[1, 2"}) {
    try {
      doc.apply_override(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("run.yaml: --set seed: expected"), std::string::npos) << e.what();
    }
  }
  doc.apply_override("seed=2");
  EXPECT_EQ(doc.root()["seed"].as<int>(), 2);
}

TEST(StrictYaml, OneLineWhateverTheKey) {
  const std::string e = load_error("\"a\\nb\": 1\n\"a\\nb\": 2\n");
  EXPECT_NE(e.find("'a\\nb' again"), std::string::npos) << e;
}

TEST(InputFiles, SizeLimitAndNonFiles) {
  const auto dir = std::filesystem::temp_directory_path() / ("floe_strict_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string big = (dir / "big.yaml").string();
  { std::ofstream(big) << "seed: 1\n"; }
  std::filesystem::resize_file(big, floe::core::limits::kMaxDocumentBytes + 1);
  try {
    ConfigDocument::load_file(big);
    ADD_FAILURE() << "accepted";
  } catch (const floe::core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), big + ": expected a file of at most 16 MiB (16777216 bytes), got a larger one");
  }
  EXPECT_THROW(ConfigDocument::load_file(dir.string()), floe::core::InputError);
  EXPECT_THROW(ConfigDocument::load_file((dir / "missing.yaml").string()), floe::core::InputError);
  std::filesystem::remove_all(dir);
}

TEST(Decimal, Grammar) {
  double v = 0;
  for (const std::string ok : {"0", "-0", "1", "+1", "1.", ".5", "1.5e3", "1E-3", "-2.5e+2", "0.25"})
    EXPECT_TRUE(floe::core::parse_decimal(ok, v)) << ok;
  EXPECT_TRUE(floe::core::parse_decimal("1.5e3", v) && v == 1500.0);
  for (const std::string bad : {"", " 1", "1 ", "0x10", "0X1p3", "inf", "nan", ".inf", "1e", "e5", ".", "+", "--1",
                                "1_000", "010", "00.5", "1e400", "1e-400", "2.0.1", "1,5", "\xd9\xa1"})
    EXPECT_FALSE(floe::core::parse_decimal(bad, v)) << bad;
  EXPECT_TRUE(floe::core::parse_decimal("010", v, true) && v == 10.0);  // CSV: zero-padded is plain decimal
  std::int64_t i = 0;
  EXPECT_TRUE(floe::core::parse_decimal_integer("-42", i) && i == -42);
  EXPECT_FALSE(floe::core::parse_decimal_integer("4.0", i));
  EXPECT_FALSE(floe::core::parse_decimal_integer("99999999999999999999", i));
}

TEST(StrictCsv, DecimalCellsAndOneHeader) {
  EXPECT_THROW(floe::core::parse_numeric_csv("x\n0x10\n", "p.csv", {"x"}), floe::core::InputError);
  try {
    floe::core::parse_numeric_csv("x,y,x\n1,2,3\n", "p.csv", {"x"});
    ADD_FAILURE() << "accepted";
  } catch (const floe::core::InputError& e) {
    EXPECT_STREQ(e.what(), "p.csv:1: header: expected each column once, got 'x' twice");
  }
  try {
    floe::core::parse_numeric_csv("x\n1\x01\n", "p.csv", {"x"});
    ADD_FAILURE() << "accepted";
  } catch (const floe::core::InputError& e) {
    EXPECT_STREQ(e.what(), "p.csv:2: column 'x': expected a finite number, got '1\\x01'");
  }
  EXPECT_EQ(floe::core::parse_numeric_csv("x\n007.5\n", "p.csv", {"x"}).rows[0][0], 7.5);
}
