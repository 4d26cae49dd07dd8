#include "floe/core/config.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace floe::core {

namespace {

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

bool scalar_to_double(const YAML::Node& node, double& out) {
  if (!node.IsDefined() || !node.IsScalar()) return false;
  const std::string& text = node.Scalar();
  if (text.empty()) return false;
  // YAML spellings of non-finite numbers are rejected: configs must be finite.
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) return false;
    out = v;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

bool scalar_to_int64(const YAML::Node& node, std::int64_t& out) {
  if (!node.IsDefined() || !node.IsScalar()) return false;
  const std::string& text = node.Scalar();
  if (text.empty()) return false;
  try {
    std::size_t used = 0;
    const long long v = std::stoll(text, &used, 10);
    if (used != text.size()) return false;
    out = v;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

Check<double> in_range(double lo, double hi) {
  return {"a number in [" + format_number(lo) + ", " + format_number(hi) + "]",
          [lo, hi](const double& v) { return v >= lo && v <= hi; }};
}
Check<double> positive() {
  return {"a number > 0", [](const double& v) { return v > 0; }};
}
Check<double> nonnegative() {
  return {"a number >= 0", [](const double& v) { return v >= 0; }};
}
Check<double> at_least(double lo) {
  return {"a number >= " + format_number(lo), [lo](const double& v) { return v >= lo; }};
}
Check<int> int_in_range(int lo, int hi) {
  return {"an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
          [lo, hi](const int& v) { return v >= lo && v <= hi; }};
}
Check<int> int_at_least(int lo) {
  return {"an integer >= " + std::to_string(lo), [lo](const int& v) { return v >= lo; }};
}
Check<std::int64_t> int64_at_least(std::int64_t lo) {
  return {"an integer >= " + std::to_string(lo), [lo](const std::int64_t& v) { return v >= lo; }};
}
Check<std::string> one_of(std::vector<std::string> choices) {
  std::string text = "one of";
  for (std::size_t i = 0; i < choices.size(); ++i) text += (i ? ", " : " ") + choices[i];
  return {text, [choices](const std::string& v) {
            for (const auto& c : choices)
              if (c == v) return true;
            return false;
          }};
}
Check<std::string> non_empty() {
  return {"a non-empty string", [](const std::string& v) { return !v.empty(); }};
}

std::string describe_node(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a sequence of " + std::to_string(node.size());
  return "'" + node.Scalar() + "'";
}

// ---- converters -----------------------------------------------------------

template <>
bool convert_node<double>(const YAML::Node& node, double& out) {
  return scalar_to_double(node, out);
}
template <>
std::string type_name<double>() {
  return "a finite number";
}

template <>
bool convert_node<std::int64_t>(const YAML::Node& node, std::int64_t& out) {
  return scalar_to_int64(node, out);
}
template <>
std::string type_name<std::int64_t>() {
  return "an integer";
}

template <>
bool convert_node<int>(const YAML::Node& node, int& out) {
  std::int64_t v = 0;
  if (!scalar_to_int64(node, v) || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    return false;
  out = static_cast<int>(v);
  return true;
}
template <>
std::string type_name<int>() {
  return "an integer";
}

template <>
bool convert_node<bool>(const YAML::Node& node, bool& out) {
  if (!node.IsDefined() || !node.IsScalar()) return false;
  const std::string& t = node.Scalar();
  if (t == "true" || t == "True" || t == "TRUE") {
    out = true;
    return true;
  }
  if (t == "false" || t == "False" || t == "FALSE") {
    out = false;
    return true;
  }
  return false;
}
template <>
std::string type_name<bool>() {
  return "true or false";
}

template <>
bool convert_node<std::string>(const YAML::Node& node, std::string& out) {
  if (!node.IsDefined() || !node.IsScalar()) return false;
  out = node.Scalar();
  return true;
}
template <>
std::string type_name<std::string>() {
  return "a string";
}

template <>
bool convert_node<std::vector<double>>(const YAML::Node& node, std::vector<double>& out) {
  if (!node.IsDefined() || !node.IsSequence()) return false;
  out.clear();
  for (const auto& item : node) {
    double v = 0;
    if (!scalar_to_double(item, v)) return false;
    out.push_back(v);
  }
  return true;
}
template <>
std::string type_name<std::vector<double>>() {
  return "a sequence of finite numbers";
}

template <>
bool convert_node<std::vector<std::string>>(const YAML::Node& node, std::vector<std::string>& out) {
  if (!node.IsDefined() || !node.IsSequence()) return false;
  out.clear();
  for (const auto& item : node) {
    if (!item.IsScalar()) return false;
    out.push_back(item.Scalar());
  }
  return true;
}
template <>
std::string type_name<std::vector<std::string>>() {
  return "a sequence of strings";
}

#define FLOE_FIXED_ARRAY(N)                                                          \
  template <>                                                                        \
  bool convert_node<std::array<double, N>>(const YAML::Node& node, std::array<double, N>& out) { \
    std::vector<double> v;                                                           \
    if (!convert_node(node, v) || v.size() != N) return false;                       \
    for (std::size_t i = 0; i < N; ++i) out[i] = v[i];                               \
    return true;                                                                     \
  }                                                                                  \
  template <>                                                                        \
  std::string type_name<std::array<double, N>>() {                                   \
    return "a sequence of " #N " finite numbers";                                    \
  }
FLOE_FIXED_ARRAY(2)
FLOE_FIXED_ARRAY(3)
FLOE_FIXED_ARRAY(5)
FLOE_FIXED_ARRAY(6)
#undef FLOE_FIXED_ARRAY

template <>
bool convert_node<Eigen::Vector3d>(const YAML::Node& node, Eigen::Vector3d& out) {
  std::array<double, 3> a{};
  if (!convert_node(node, a)) return false;
  out = Eigen::Vector3d(a[0], a[1], a[2]);
  return true;
}
template <>
std::string type_name<Eigen::Vector3d>() {
  return "a sequence of 3 finite numbers";
}

template <>
bool convert_node<Eigen::Vector2d>(const YAML::Node& node, Eigen::Vector2d& out) {
  std::array<double, 2> a{};
  if (!convert_node(node, a)) return false;
  out = Eigen::Vector2d(a[0], a[1]);
  return true;
}
template <>
std::string type_name<Eigen::Vector2d>() {
  return "a sequence of 2 finite numbers";
}

// ---- ConfigReader -----------------------------------------------------------

ConfigReader::ConfigReader(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)),
      file_(std::move(file)),
      path_(std::move(path)),
      consumed_(std::make_shared<std::set<std::string>>()) {
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
    throw ConfigError(file_ + ": " + (path_.empty() ? std::string("(top level)") : path_) +
                      ": expected a map, got " + describe_node(node_));
}

std::string ConfigReader::path_of(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool ConfigReader::has(const std::string& key) const {
  if (!node_.IsDefined() || !node_.IsMap()) return false;
  const YAML::Node v = node_[key];
  return v.IsDefined() && !v.IsNull();
}

std::vector<std::string> ConfigReader::keys() const {
  std::vector<std::string> out;
  if (!node_.IsDefined() || !node_.IsMap()) return out;
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

YAML::Node ConfigReader::raw(const std::string& key) const {
  consumed_->insert(key);
  if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node();
  return node_[key];
}

ConfigReader ConfigReader::section(const std::string& key) const {
  if (!has(key)) fail(key, "a map", "nothing (the key is missing)");
  const YAML::Node v = node_[key];
  if (!v.IsMap()) fail(key, "a map", describe_node(v));
  consumed_->insert(key);
  return ConfigReader(v, file_, path_of(key));
}

ConfigReader ConfigReader::optional_section(const std::string& key) const {
  consumed_->insert(key);
  if (!has(key)) return ConfigReader(YAML::Node(YAML::NodeType::Map), file_, path_of(key));
  const YAML::Node v = node_[key];
  if (!v.IsMap()) fail(key, "a map", describe_node(v));
  return ConfigReader(v, file_, path_of(key));
}

void ConfigReader::sequence(const std::string& key, const std::function<void(ConfigReader&, std::size_t)>& each,
                            bool required) const {
  consumed_->insert(key);
  if (!has(key)) {
    if (required) fail(key, "a sequence of maps", "nothing (the key is missing)");
    return;
  }
  const YAML::Node v = node_[key];
  if (!v.IsSequence()) fail(key, "a sequence of maps", describe_node(v));
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string item_path = path_of(key) + "[" + std::to_string(i) + "]";
    if (!v[i].IsMap())
      throw ConfigError(file_ + ": " + item_path + ": expected a map, got " + describe_node(v[i]));
    ConfigReader item(v[i], file_, item_path);
    each(item, i);
    item.finish();
  }
}

void ConfigReader::finish() const {
  if (!node_.IsDefined() || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (!consumed_->count(key)) fail(key, "a known key here", "an unknown key");
  }
}

void ConfigReader::fail(const std::string& key, const std::string& expected, const std::string& got) const {
  throw ConfigError(file_ + ": " + path_of(key) + ": expected " + expected + ", got " + got);
}

// ---- ConfigDocument ---------------------------------------------------------

ConfigDocument ConfigDocument::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return from_string(buffer.str(), path);
}

ConfigDocument ConfigDocument::from_string(const std::string& text, const std::string& name) {
  ConfigDocument doc;
  doc.file_ = name;
  try {
    doc.root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (doc.root_.IsNull()) doc.root_ = YAML::Node(YAML::NodeType::Map);
  if (!doc.root_.IsMap()) throw ConfigError(name + ": (top level): expected a map, got " + describe_node(doc.root_));
  return doc;
}

void ConfigDocument::apply_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(file_ + ": --set " + assignment + ": expected key.path=value, got no '='");
  const std::string key_path = assignment.substr(0, eq);
  const std::string value_text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file_ + ": " + key_path + ": expected a YAML value after '=', got '" + value_text + "'");
  }
  std::vector<std::string> parts;
  std::stringstream ss(key_path);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw ConfigError(file_ + ": --set " + assignment + ": expected key.path=value, got an empty key");
    parts.push_back(part);
  }
  // yaml-cpp nodes are handles: walk with copies, assign through operator[].
  std::vector<YAML::Node> chain{root_};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next.IsDefined() || next.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[i]];
    } else if (!next.IsMap()) {
      std::string so_far;
      for (std::size_t j = 0; j <= i; ++j) so_far += (j ? "." : "") + parts[j];
      throw ConfigError(file_ + ": " + so_far + ": expected a map to set '" + key_path + "' in, got " +
                        describe_node(next));
    }
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
}

ConfigReader ConfigDocument::section(const std::string& name) const {
  used_->insert(name);
  return reader().section(name);
}

ConfigReader ConfigDocument::optional_section(const std::string& name) const {
  used_->insert(name);
  return reader().optional_section(name);
}

std::string ConfigDocument::dump() const {
  YAML::Emitter out;
  out << root_;
  return out.c_str();
}

}  // namespace floe::core
