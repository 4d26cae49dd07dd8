#include "floe/core/args.hpp"

#include <cmath>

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

double Args::number(const std::string& name, double fallback) {
  const auto v = option(name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    const double d = std::stod(*v, &used);
    if (used == v->size() && std::isfinite(d)) return d;
  } catch (const std::exception&) {
  }
  throw UsageError(name + ": expected a finite number, got '" + *v + "'");
}

int Args::integer(const std::string& name, int fallback) {
  const auto v = option(name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    const int i = std::stoi(*v, &used);
    if (used == v->size()) return i;
  } catch (const std::exception&) {
  }
  throw UsageError(name + ": expected an integer, got '" + *v + "'");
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
