// Reading user input as text: bounded file reads, strict decimal numbers
// for every number floe reads from a file or a command line (YAML, JSON,
// CSV), and one-line message pieces.
//
// Accepted: [+-] digits [. digits] [(e|E) [+-] digits], or [+-] . digits
// [exponent] (".5"), "5." too. Refused: hexadecimal ("0x10", "0x1p3"),
// "inf"/"nan" and the YAML spellings ".inf"/".nan", digit separators,
// whitespace, and values that overflow or underflow a double. Unless
// `leading_zeros` is set, an integer part of more than one digit may not
// start with 0 ("010" is 8 to a YAML 1.1 reader and 10 to others; JSON
// forbids it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace floe::core {

bool parse_decimal(const std::string& text, double& out, bool leading_zeros = false);
// An integer: the decimal grammar without fraction or exponent.
bool parse_decimal_integer(const std::string& text, std::int64_t& out, bool leading_zeros = false);

// The whole file as bytes; InputError naming the file when it cannot be read,
// is a directory or is larger than `max_bytes` (the limit is in the message;
// checked while reading, so a FIFO or a device is bounded too).
std::string read_input_file(const std::string& path, std::size_t max_bytes);

// `text` with line breaks written as \n (an error message is one line).
std::string one_line(const std::string& text);

// `text` made safe for a one-line message: control and non-ASCII bytes as
// \xNN (\n, \t, \r as such), cut to at most `max_chars` with "..." after.
std::string printable(const std::string& text, std::size_t max_chars = 60);

}  // namespace floe::core
