#include "floe/core/input_text.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "floe/core/error.hpp"

namespace floe::core {

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Checks the grammar; `integer` forbids the fraction and the exponent.
bool decimal_grammar(const std::string& s, bool integer, bool leading_zeros) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  const std::size_t int_start = i;
  while (i < n && is_digit(s[i])) ++i;
  const std::size_t int_digits = i - int_start;
  if (!leading_zeros && int_digits > 1 && s[int_start] == '0') return false;
  std::size_t frac_digits = 0;
  if (i < n && s[i] == '.') {
    if (integer) return false;
    ++i;
    const std::size_t frac_start = i;
    while (i < n && is_digit(s[i])) ++i;
    frac_digits = i - frac_start;
  }
  if (int_digits + frac_digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    if (integer) return false;
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    const std::size_t exp_start = i;
    while (i < n && is_digit(s[i])) ++i;
    if (i == exp_start) return false;
  }
  return i == n;
}

}  // namespace

bool parse_decimal(const std::string& text, double& out, bool leading_zeros) {
  if (!decimal_grammar(text, false, leading_zeros)) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  // Underflow: a nonzero number too small for a double is refused, not read as 0.
  if (errno == ERANGE) return false;
  out = v;
  return true;
}

bool parse_decimal_integer(const std::string& text, std::int64_t& out, bool leading_zeros) {
  if (!decimal_grammar(text, true, leading_zeros)) return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || errno == ERANGE) return false;
  out = static_cast<std::int64_t>(v);
  return true;
}

std::string one_line(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else
      out += c;
  }
  return out;
}

std::string read_input_file(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": cannot read the file (it is a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the file");
  // Read in chunks up to the limit: a FIFO or /dev/zero has no size to check first.
  std::string text;
  char chunk[1 << 16];
  while (in) {
    in.read(chunk, sizeof chunk);
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    if (text.size() + got > max_bytes)
      throw InputError(path + ": expected a file of at most " + std::to_string(max_bytes >> 20) + " MiB (" +
                       std::to_string(max_bytes) + " bytes), got a larger one");
    text.append(chunk, got);
  }
  if (in.bad()) throw InputError(path + ": cannot read the file");
  return text;
}


std::string printable(const std::string& text, std::size_t max_chars) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= max_chars) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace floe::core
