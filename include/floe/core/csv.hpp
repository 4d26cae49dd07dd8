// Numeric CSV files with a header row (vehicle inputs, GP query points).
// Errors name the file, the 1-based line and the column:
//     inputs.csv:17: column 'rpm': expected a finite number, got 'abc'
#pragma once

#include <string>
#include <vector>

#include "floe/core/error.hpp"

namespace floe::core {

struct CsvTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // one vector per data row, in header order
  std::vector<int> lines;                 // 1-based file line of each row

  // Index of a column; InputError when absent.
  std::size_t column(const std::string& name) const;
  std::vector<double> values(const std::string& name) const;
};

// Reads a CSV whose header contains at least `required_columns` (extra columns
// are kept). Blank lines and lines starting with '#' are skipped. Every cell
// must be a finite number.
CsvTable read_numeric_csv(const std::string& path, const std::vector<std::string>& required_columns);
CsvTable parse_numeric_csv(const std::string& text, const std::string& name,
                           const std::vector<std::string>& required_columns);

}  // namespace floe::core
