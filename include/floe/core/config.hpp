// Strict YAML configuration loading.
//
// One YAML file describes a whole run. Each component fills a plain struct
// from its block through a ConfigReader, which
//   - keeps the struct's value (the documented default) when a key is absent
//     and the key is optional;
//   - rejects missing required keys, wrong types and out-of-range values;
//   - rejects unknown keys when finish() is called;
// and reports every error as ONE line:
//     FILE: key.path: expected <what>, got <what>
// through ConfigError. Processes and the `floe` tool turn ConfigError into
// that line on stderr and exit code 2, before anything starts.
#pragma once

#include <yaml-cpp/yaml.h>

#include "floe/core/error.hpp"

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace floe::core {

class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

// A constraint on a loaded value, with the text shown after "expected".
template <class T>
struct Check {
  std::string expected;                     // e.g. "a number in [0, 1]"
  std::function<bool(const T&)> ok;         // empty: always ok
};

Check<double> in_range(double lo, double hi);  // lo <= v <= hi
Check<double> positive();                      // v > 0
Check<double> nonnegative();                   // v >= 0
Check<double> at_least(double lo);             // v >= lo
Check<int> int_in_range(int lo, int hi);
Check<int> int_at_least(int lo);
Check<std::int64_t> int64_at_least(std::int64_t lo);
Check<std::string> one_of(std::vector<std::string> choices);
Check<std::string> non_empty();

// Text describing a YAML node for the "got ..." part of an error.
std::string describe_node(const YAML::Node& node);

// Reads one map node. Copies share the record of consumed keys, so
// finish() sees keys read through any copy.
class ConfigReader {
 public:
  ConfigReader(YAML::Node node, std::string file, std::string path);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  // Full dotted key path of a key in this node, e.g. "sim.vehicle.rtol".
  std::string path_of(const std::string& key) const;

  bool has(const std::string& key) const;
  std::vector<std::string> keys() const;
  YAML::Node raw(const std::string& key) const;  // marks the key consumed

  template <class T>
  void required(const std::string& key, T& out, const Check<T>& check = {}) {
    if (!has(key)) fail(key, expected_text<T>(check), "nothing (the key is missing)");
    read(key, out, check);
  }
  template <class T>
  void optional(const std::string& key, T& out, const Check<T>& check = {}) {
    if (!has(key)) {
      consumed_->insert(key);
      return;
    }
    read(key, out, check);
  }
  // Enumerations spelled as strings in YAML.
  template <class E>
  void optional_enum(const std::string& key, E& out, const std::vector<std::pair<std::string, E>>& names) {
    if (!has(key)) return;
    read_enum(key, out, names);
  }
  template <class E>
  void required_enum(const std::string& key, E& out, const std::vector<std::pair<std::string, E>>& names) {
    if (!has(key)) fail(key, enum_expected(names), "nothing (the key is missing)");
    read_enum(key, out, names);
  }

  // Sub-map. `section` requires it; `optional_section` returns a reader on an
  // empty map when absent (so defaults apply and finish() is trivially fine).
  ConfigReader section(const std::string& key) const;
  ConfigReader optional_section(const std::string& key) const;
  // Sequence of maps: calls each(reader_for_item, index).
  void sequence(const std::string& key, const std::function<void(ConfigReader&, std::size_t)>& each,
                bool required = false) const;

  // Throws on the first key of this map that was never read.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& got) const;

 private:
  template <class T>
  static std::string expected_text(const Check<T>& check);
  template <class T>
  void read(const std::string& key, T& out, const Check<T>& check);
  template <class E>
  void read_enum(const std::string& key, E& out, const std::vector<std::pair<std::string, E>>& names) {
    std::string text;
    read(key, text, Check<std::string>{});
    for (const auto& [name, value] : names)
      if (name == text) {
        out = value;
        return;
      }
    fail(key, enum_expected(names), "'" + text + "'");
  }
  template <class E>
  static std::string enum_expected(const std::vector<std::pair<std::string, E>>& names) {
    std::string s = "one of";
    for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : " ") + names[i].first;
    return s;
  }

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> consumed_;
};

// Converters from a YAML node to a value; false when the node is not of that
// type. `type_name<T>()` is the "expected" text for the type.
template <class T>
bool convert_node(const YAML::Node& node, T& out);
template <class T>
std::string type_name();
// The supported types (defined in config.cpp).
template <>
bool convert_node<double>(const YAML::Node& node, double& out);
template <>
std::string type_name<double>();
template <>
bool convert_node<std::int64_t>(const YAML::Node& node, std::int64_t& out);
template <>
std::string type_name<std::int64_t>();
template <>
bool convert_node<int>(const YAML::Node& node, int& out);
template <>
std::string type_name<int>();
template <>
bool convert_node<bool>(const YAML::Node& node, bool& out);
template <>
std::string type_name<bool>();
template <>
bool convert_node<std::string>(const YAML::Node& node, std::string& out);
template <>
std::string type_name<std::string>();
template <>
bool convert_node<std::vector<double>>(const YAML::Node& node, std::vector<double>& out);
template <>
std::string type_name<std::vector<double>>();
template <>
bool convert_node<std::vector<std::string>>(const YAML::Node& node, std::vector<std::string>& out);
template <>
std::string type_name<std::vector<std::string>>();
template <>
bool convert_node<std::array<double, 2>>(const YAML::Node& node, std::array<double, 2>& out);
template <>
std::string type_name<std::array<double, 2>>();
template <>
bool convert_node<std::array<double, 3>>(const YAML::Node& node, std::array<double, 3>& out);
template <>
std::string type_name<std::array<double, 3>>();
template <>
bool convert_node<std::array<double, 5>>(const YAML::Node& node, std::array<double, 5>& out);
template <>
std::string type_name<std::array<double, 5>>();
template <>
bool convert_node<std::array<double, 6>>(const YAML::Node& node, std::array<double, 6>& out);
template <>
std::string type_name<std::array<double, 6>>();
template <>
bool convert_node<Eigen::Vector3d>(const YAML::Node& node, Eigen::Vector3d& out);
template <>
std::string type_name<Eigen::Vector3d>();
template <>
bool convert_node<Eigen::Vector2d>(const YAML::Node& node, Eigen::Vector2d& out);
template <>
std::string type_name<Eigen::Vector2d>();

template <class T>
std::string ConfigReader::expected_text(const Check<T>& check) {
  return check.expected.empty() ? type_name<T>() : check.expected;
}

template <class T>
void ConfigReader::read(const std::string& key, T& out, const Check<T>& check) {
  consumed_->insert(key);
  const YAML::Node value = node_[key];
  T parsed{};
  if (!convert_node(value, parsed)) fail(key, expected_text(check), describe_node(value));
  if (check.ok && !check.ok(parsed)) fail(key, expected_text(check), describe_node(value));
  out = std::move(parsed);
}

// A parsed YAML file with `--set key.path=value` overrides applied.
class ConfigDocument {
 public:
  // Throws ConfigError "FILE: cannot read ..." / "FILE:LINE: YAML syntax error ...".
  static ConfigDocument load_file(const std::string& path);
  static ConfigDocument from_string(const std::string& text, const std::string& name);

  // "a.b.c=value"; the value is parsed as YAML (so "[1, 2]" is a sequence).
  // Intermediate maps are created; the loaders then reject unknown keys.
  void apply_override(const std::string& assignment);

  const std::string& file() const { return file_; }
  YAML::Node root() const { return root_; }
  ConfigReader reader() const { return ConfigReader(root_, file_, ""); }
  // Reader for a top-level section (e.g. "sim"); ConfigError when missing.
  // Both record the section as used (see used_sections()).
  ConfigReader section(const std::string& name) const;
  // An empty map when absent.
  ConfigReader optional_section(const std::string& name) const;
  // Top-level sections read through section()/optional_section() so far;
  // `floe check` uses it to find top-level keys nobody reads.
  std::set<std::string> used_sections() const { return *used_; }
  // The document as YAML text (what the run actually used).
  std::string dump() const;

 private:
  YAML::Node root_;
  std::string file_;
  std::shared_ptr<std::set<std::string>> used_ = std::make_shared<std::set<std::string>>();
};

}  // namespace floe::core
