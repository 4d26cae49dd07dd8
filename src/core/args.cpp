#include "floe/core/args.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "floe/core/input_text.hpp"

namespace floe::core {

Args::Args(std::vector<std::string> args, std::string usage) : usage_(std::move(usage)) {
  for (auto& a : args) {
    if (a == "--help" || a == "-h")
      help_ = true;
    else
      args_.push_back(std::move(a));
  }
}

bool Args::flag(const std::string& name) {
  bool found = false;
  for (auto it = args_.begin(); it != args_.end();) {
    if (*it == name) {
      found = true;
      it = args_.erase(it);
    } else {
      ++it;
    }
  }
  return found;
}

std::vector<std::string> Args::options(const std::string& name) {
  std::vector<std::string> values;
  for (auto it = args_.begin(); it != args_.end();) {
    if (*it == name) {
      if (it + 1 == args_.end()) throw UsageError(name + ": expected a value after it, got nothing\nusage: " + usage_);
      values.push_back(*(it + 1));
      it = args_.erase(it, it + 2);
    } else if (it->rfind(name + "=", 0) == 0) {
      values.push_back(it->substr(name.size() + 1));
      it = args_.erase(it);
    } else {
      ++it;
    }
  }
  return values;
}

std::optional<std::string> Args::option(const std::string& name) {
  auto values = options(name);
  if (values.empty()) return std::nullopt;
  if (values.size() > 1) throw UsageError(name + ": expected it once, got " + std::to_string(values.size()) + " times");
  return values.front();
}

// Decimal only, as in every file floe reads (no 0x10, no inf).
double Args::number(const std::string& name, double fallback) {
  const auto v = option(name);
  if (!v) return fallback;
  double d = 0;
  if (parse_decimal(*v, d, true)) return d;
  throw UsageError(name + ": expected a finite number, got '" + printable(*v) + "'");
}

int Args::integer(const std::string& name, int fallback) {
  const auto v = option(name);
  if (!v) return fallback;
  std::int64_t i = 0;
  if (parse_decimal_integer(*v, i, true) && i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max())
    return static_cast<int>(i);
  throw UsageError(name + ": expected an integer, got '" + printable(*v) + "'");
}

std::vector<std::string> Args::positionals(std::size_t min_count, std::size_t max_count) {
  for (const auto& a : args_)
    if (a.size() > 1 && a[0] == '-' && a[1] == '-') throw UsageError(a + ": unknown option\nusage: " + usage_);
  if (args_.size() < min_count || args_.size() > max_count)
    throw UsageError("expected " +
                     (min_count == max_count ? std::to_string(min_count)
                                             : std::to_string(min_count) + " to " + std::to_string(max_count)) +
                     " arguments, got " + std::to_string(args_.size()) + "\nusage: " + usage_);
  return args_;
}

}  // namespace floe::core
