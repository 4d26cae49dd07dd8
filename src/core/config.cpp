#include "floe/core/config.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include "floe/core/limits.hpp"
#include "floe/core/input_text.hpp"

namespace floe::core {

namespace {

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

// Numbers and booleans come from plain scalars only: a quoted "5" is a
// string, and an explicit tag (!!float, !custom) is not a number either.
bool plain_scalar(const YAML::Node& node) {
  if (!node.IsDefined() || !node.IsScalar()) return false;
  const std::string& tag = node.Tag();
  return tag.empty() || tag == "?";
}

bool scalar_to_double(const YAML::Node& node, double& out) {
  // Decimal only: no hexadecimal, no YAML .inf / .nan, no octal surprises.
  return plain_scalar(node) && parse_decimal(node.Scalar(), out);
}

bool scalar_to_int64(const YAML::Node& node, std::int64_t& out) {
  return plain_scalar(node) && parse_decimal_integer(node.Scalar(), out);
}

std::string where(const std::string& file, const YAML::Mark& mark) {
  return mark.is_null() || mark.line < 0 ? file : file + ":" + std::to_string(mark.line + 1);
}

// Walks the parse events of a document before it is loaded, so that what
// yaml-cpp would silently accept is refused with one line naming the key:
// duplicate keys (yaml-cpp keeps one of them) in block and flow maps at any
// depth, explicit nulls ("~", "null", nothing after the colon), keys that
// are not plain strings (maps, sequences, aliases, null as keys), recursive
// aliases, nesting deeper than limits::kMaxDocumentDepth, more than
// limits::kMaxDocumentNodes nodes once aliases are expanded (an "alias bomb"
// is a few lines that expand to billions of nodes), and a second document.
class StrictScanner : public YAML::EventHandler {
 public:
  StrictScanner(std::string file, std::string base_path, bool top_null_ok)
      : file_(std::move(file)), base_(std::move(base_path)), top_null_ok_(top_null_ok) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) soft(mark, "(top level)", "one YAML document", "a second document ('---')");
  }
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    if (key_position()) {
      soft(mark, path(), "a string key", "null");
      stack_.back().expect_key = false;
      return;
    }
    if (stack_.empty()) {
      if (!top_null_ok_) soft(mark, path(), "a value", "null");
      return;
    }
    // An empty value's mark is the next token's: name the key's line instead.
    YAML::Mark at = mark;
    if (stack_.back().map) at.line = stack_.back().key_line;
    soft(at, path(), "a value", "null ('~', 'null' or nothing after the key)");
    complete(mark, 1, anchor);
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    if (key_position()) {
      soft(mark, path(), "a string key", "an alias");
      stack_.back().expect_key = false;
      return;
    }
    if (open_anchors_.count(anchor)) fail(mark, path(), "an alias to a finished node", "a recursive alias");
    const auto it = sizes_.find(anchor);
    complete(mark, it == sizes_.end() ? 1 : it->second, YAML::NullAnchor);
  }

  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string& value) override {
    if (key_position()) {
      Frame& f = stack_.back();
      const auto [it, inserted] = f.keys.emplace(value, mark.line + 1);
      if (!inserted) {
        f.key = value;
        f.expect_key = false;  // the path names the key itself
        soft(mark, path(), "each key once in a map",
             "'" + printable(value) + "' again (first on line " + std::to_string(it->second) + ")");
      }
      f.key = value;
      f.key_line = mark.line;
      f.expect_key = false;
      add(mark, 1);
      return;
    }
    complete(mark, 1, anchor);
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(mark, anchor, true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool map = false;
    bool expect_key = true;
    std::size_t index = 0;
    std::string key;
    int key_line = 0;                 // 0-based line of `key`
    std::map<std::string, int> keys;  // key -> 1-based line
    std::uint64_t size = 1;
    YAML::anchor_t anchor = YAML::NullAnchor;
    YAML::Mark mark;
  };

  bool key_position() const { return !stack_.empty() && stack_.back().map && stack_.back().expect_key; }

  std::string path() const {
    std::string p = base_;
    for (const Frame& f : stack_) {
      if (f.map) {
        if (f.expect_key) break;  // between keys: the map itself
        p += (p.empty() ? "" : ".") + printable(f.key, 40);
      } else {
        p += "[" + std::to_string(f.index) + "]";
      }
    }
    return p.empty() ? "(top level)" : p;
  }

  void open(const YAML::Mark& mark, YAML::anchor_t anchor, bool map) {
    if (key_position()) {
      soft(mark, path(), "a string key", map ? "a map" : "a sequence");
      stack_.back().expect_key = false;  // the complex key then counts as the key
      stack_.back().key = "?";
    }
    if (static_cast<int>(stack_.size()) >= limits::kMaxDocumentDepth)
      fail(mark, path(), "at most " + std::to_string(limits::kMaxDocumentDepth) + " nested maps and sequences",
           "deeper nesting");
    Frame f;
    f.map = map;
    f.anchor = anchor;
    f.mark = mark;
    stack_.push_back(std::move(f));
    if (anchor != YAML::NullAnchor) open_anchors_.insert(anchor);
  }

  void close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    if (f.anchor != YAML::NullAnchor) open_anchors_.erase(f.anchor);
    complete(f.mark, f.size, f.anchor);
  }

  // A value of `size` nodes (aliases expanded) ends in the current container.
  void complete(const YAML::Mark& mark, std::uint64_t size, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) sizes_[anchor] = size;
    if (stack_.empty()) return;
    add(mark, size);
    Frame& f = stack_.back();
    if (f.map)
      f.expect_key = true;
    else
      ++f.index;
  }

  void add(const YAML::Mark& mark, std::uint64_t size) {
    Frame& f = stack_.back();
    f.size += size;
    if (f.size > limits::kMaxDocumentNodes)
      fail(mark, path(), "at most " + std::to_string(limits::kMaxDocumentNodes) + " nodes (aliases expanded)",
           "more");
  }

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& at, const std::string& expected,
                         const std::string& got) const {
    throw ConfigError(where(file_, mark) + ": " + at + ": expected " + expected + ", got " + got);
  }
  // A finding that does not endanger the parse is kept until the document
  // has been read to its end, so that a YAML syntax error further down (a
  // truncated file often looks like a null first) is the one reported.
  void soft(const YAML::Mark& mark, const std::string& at, const std::string& expected, const std::string& got) {
    if (first_.empty()) first_ = where(file_, mark) + ": " + at + ": expected " + expected + ", got " + got;
  }

 public:
  // Throws the first finding, if any (after the whole document was parsed).
  void finish() const {
    if (!first_.empty()) throw ConfigError(first_);
  }

 private:
  std::string first_;

  std::string file_;
  std::string base_;
  bool top_null_ok_;
  int documents_ = 0;
  std::vector<Frame> stack_;
  std::unordered_map<YAML::anchor_t, std::uint64_t> sizes_;
  std::set<YAML::anchor_t> open_anchors_;
};

// Parses `text` with yaml-cpp twice: once through the StrictScanner, then
// into nodes. `base_path` prefixes the key paths of messages.
YAML::Node load_strict(const std::string& text, const std::string& file, const std::string& base_path,
                       bool top_null_ok) {
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    StrictScanner scanner(file, base_path, top_null_ok);
    while (parser.HandleNextDocument(scanner)) {
    }
    scanner.finish();
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where(file, e.mark) + ": YAML syntax error: " + printable(e.msg, 200));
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
  if (node.Tag() == "!") return "the quoted string '" + printable(node.Scalar()) + "'";
  return "'" + printable(node.Scalar()) + "'";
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
  if (!plain_scalar(node)) return false;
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
  // A missing key of a const map is an invalid node that throws on any
  // question but IsDefined(): hand out an empty (null) node instead.
  const YAML::Node v = node_[key];
  return v.IsDefined() ? v : YAML::Node();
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
  throw ConfigError(file_ + ": " + path_of(printable(key, 40)) + ": expected " + one_line(expected) + ", got " +
                    printable(got, 120));
}

// ---- ConfigDocument ---------------------------------------------------------

ConfigDocument ConfigDocument::load_file(const std::string& path) {
  return from_string(read_input_file(path, limits::kMaxDocumentBytes), path);
}

ConfigDocument ConfigDocument::from_string(const std::string& text, const std::string& name) {
  ConfigDocument doc;
  doc.file_ = name;
  doc.root_ = load_strict(text, name, "", true);
  if (doc.root_.IsNull()) doc.root_ = YAML::Node(YAML::NodeType::Map);
  if (!doc.root_.IsMap()) throw ConfigError(name + ": (top level): expected a map, got " + describe_node(doc.root_));
  return doc;
}

void ConfigDocument::apply_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(file_ + ": --set " + printable(assignment) + ": expected key.path=value, got no '='");
  const std::string key_path = assignment.substr(0, eq);
  const std::string shown = printable(key_path, 200);
  const std::string value_text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = load_strict(value_text, file_, key_path, false);
  } catch (const ConfigError&) {
    throw ConfigError(file_ + ": --set " + shown + ": expected a YAML value after '=' (not null, no key twice), got '" +
                      printable(value_text) + "'");
  }
  if (!value.IsDefined() || value.IsNull())
    throw ConfigError(file_ + ": --set " + shown + ": expected a value after '=', got nothing");
  std::vector<std::string> parts;
  std::stringstream ss(key_path);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty())
      throw ConfigError(file_ + ": --set " + printable(assignment) + ": expected key.path=value, got an empty key");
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
      throw ConfigError(file_ + ": " + printable(so_far, 200) + ": expected a map to set '" + shown + "' in, got " +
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
