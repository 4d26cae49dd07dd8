#include "floe/core/csv.hpp"

#include "floe/core/config.hpp"
#include "floe/core/limits.hpp"
#include "floe/core/input_text.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace floe::core {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  throw InputError(file + ": header: expected a column '" + name + "', got none");
}

std::vector<double> CsvTable::values(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[c]);
  return out;
}

CsvTable parse_numeric_csv(const std::string& text, const std::string& name,
                           const std::vector<std::string>& required_columns) {
  CsvTable table;
  table.file = name;
  std::stringstream in(text);
  int line_no = 0;
  bool have_header = false;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto cells = split(t);
    if (!have_header) {
      table.header = cells;
      have_header = true;
      std::set<std::string> seen;
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (!cells[i].empty() && !seen.insert(cells[i]).second)
            throw InputError(name + ":" + std::to_string(line_no) + ": header: expected each column once, got '" +
                             printable(cells[i], 40) + "' twice");
      for (const auto& c : required_columns) table.column(c);
      continue;
    }
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (cells.size() != table.header.size())
      throw InputError(where + "expected " + std::to_string(table.header.size()) + " columns, got " +
                       std::to_string(cells.size()));
    if (table.rows.size() == limits::kMaxCsvRows)
      throw InputError(where + "expected at most " + std::to_string(limits::kMaxCsvRows) + " data rows, got more");
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      double v = 0;
      // Decimal only (no 0x10, inf, nan); zero-padded numbers are plain decimals in a CSV.
      if (!parse_decimal(cells[i], v, true))
        throw InputError(where + "column '" + printable(table.header[i], 40) + "': expected a finite number, got '" +
                         printable(cells[i]) + "'");
      row[i] = v;
    }
    table.rows.push_back(std::move(row));
    table.lines.push_back(line_no);
  }
  if (!have_header) throw InputError(name + ": expected a header line, got an empty file");
  return table;
}

CsvTable read_numeric_csv(const std::string& path, const std::vector<std::string>& required_columns) {
  return parse_numeric_csv(read_input_file(path, limits::kMaxCsvBytes), path, required_columns);
}

}  // namespace floe::core
