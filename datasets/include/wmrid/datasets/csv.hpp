// CSV tables of DESIGN.md §4: UTF-8 (a leading BOM is accepted), comma separated, LF or CRLF line
// ends, optional leading '# key: value' metadata lines, one header row, then data rows. Columns
// are found by name, in any order. No quoting: cells are numbers, or plain words in the columns
// named as text columns. Every problem is an InputError naming file, line and column.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace wmrid {

struct CsvReadOptions {
  std::vector<std::string> required;      // columns that must be present (named when missing)
  std::vector<std::string> text_columns;  // columns kept as strings, e.g. "branch"; all others are numbers
  std::size_t min_rows = 1;               // fewer data rows is an error ("header only")
};

struct CsvTable {
  std::string path;
  std::vector<std::pair<std::string, std::string>> metadata;  // in file order
  std::vector<int> metadata_line;                             // 1-based file line of each metadata entry
  std::vector<std::string> header;
  int header_line = 0;                                        // 1-based file line of the header
  std::vector<int> row_line;                                  // 1-based file line of each data row
  std::map<std::string, std::vector<double>> numbers;         // numeric columns by name
  std::map<std::string, std::vector<std::string>> texts;      // text columns by name

  bool Has(const std::string& column) const;
  // Throw InputError naming the file and the column when it is absent (or of the other kind).
  const std::vector<double>& Column(const std::string& column) const;
  const std::vector<std::string>& TextColumn(const std::string& column) const;
  std::optional<std::string> Meta(const std::string& key) const;
  int MetaLine(const std::string& key) const;  // 0 if absent
  std::size_t rows() const { return row_line.size(); }
};

CsvTable ReadCsv(const std::string& path, const CsvReadOptions& options = {});
// The same from bytes already in memory; `path` is only used in error messages.
CsvTable ParseCsv(const std::string& path, std::string_view content, const CsvReadOptions& options = {});

// Numbers are written in std::to_chars shortest round-trip form, so a re-read gives the same
// bits. Throws std::invalid_argument for columns of unequal length, a header of the wrong size,
// non-finite values, or metadata that would not read back (newlines, ':' or '#' in keys).
std::string FormatCsv(const std::vector<std::pair<std::string, std::string>>& metadata,
                      const std::vector<std::string>& header,
                      const std::vector<std::vector<double>>& columns /* column-major */);
// A whole table (numeric and text columns, in header order); path and line numbers are ignored.
std::string FormatCsv(const CsvTable& table);

// Shortest round-trip text of a finite double; throws std::invalid_argument for NaN / inf.
std::string FormatNumber(double value);
// The whole of `text` (surrounding blanks allowed) as a finite double; false otherwise.
bool ParseNumber(std::string_view text, double* value);

}  // namespace wmrid
