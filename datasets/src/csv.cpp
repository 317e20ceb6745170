#include "wmrid/datasets/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>
#include <system_error>

#include <fast_float/fast_float.h>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

constexpr std::string_view kBom = "\xEF\xBB\xBF";
constexpr std::string_view kDelimiterHint = " (wrong delimiter? columns must be separated by ',')";

enum class NumberStatus { kOk, kNotANumber, kNonFinite, kOutOfRange };

std::string_view Trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

bool IsBlank(std::string_view s) {
  for (char c : s) {
    if (c != ' ' && c != '\t') return false;
  }
  return true;
}

NumberStatus ParseNumberStatus(std::string_view text, double* value) {
  text = Trim(text);
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '-' || text.front() == '+') return NumberStatus::kNotANumber;
  }
  if (text.empty()) return NumberStatus::kNotANumber;
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (end != text.data() + text.size()) return NumberStatus::kNotANumber;
  if (ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (ec != std::errc()) return NumberStatus::kNotANumber;
  if (!std::isfinite(v)) return NumberStatus::kNonFinite;
  *value = v;
  return NumberStatus::kOk;
}

// ParseNumberStatus for an already trimmed cell, through fast_float (several times faster than
// std::from_chars on this libstdc++). fast_float 3.9 reports neither overflow nor underflow, so
// every value that is not a normal double (zero included) is parsed again by ParseNumberStatus,
// which tells them apart; both round correctly, so the bits are the same either way.
NumberStatus ParseTrimmedNumber(std::string_view text, double* value) {
  const char* first = text.data();
  const char* const last = first + text.size();
  const bool plus = first != last && *first == '+';
  if (plus) ++first;
  if (first != last && !(plus && (*first == '+' || *first == '-'))) {
    double v = 0;
    const auto [end, ec] = fast_float::from_chars(first, last, v);
    if (end == last && ec == std::errc() && std::isnormal(v)) {
      *value = v;
      return NumberStatus::kOk;
    }
  }
  return ParseNumberStatus(text, value);
}

bool HasNonAscii(std::string_view s) {
  for (char c : s) {
    if (static_cast<unsigned char>(c) >= 0x80) return true;
  }
  return false;
}

// 1-based character (code point) position of byte offset `byte` of `line`.
int CharColumn(std::string_view line, std::size_t byte) {
  int n = 1;
  for (std::size_t i = 0; i < byte && i < line.size(); ++i) {
    if ((static_cast<unsigned char>(line[i]) & 0xC0) != 0x80) ++n;
  }
  return n;
}

// Byte offset of the first byte that is not part of valid UTF-8, or npos.
std::size_t FindInvalidUtf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = 0;
    unsigned min = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, min = 0x10000;
    } else {
      return i;
    }
    if (i + len > s.size()) return i;
    unsigned cp = c & (0x7F >> len);
    for (std::size_t k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (d & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += len;
  }
  return std::string_view::npos;
}

struct Cell {
  std::string_view text;  // trimmed
  std::size_t offset;     // byte offset of the trimmed text in its line
};

std::vector<Cell> SplitCells(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t stop = comma == std::string_view::npos ? line.size() : comma;
    std::size_t a = start;
    while (a < stop && line[a] == ' ') ++a;
    std::size_t b = stop;
    while (b > a && line[b - 1] == ' ') --b;
    cells.push_back({line.substr(a, b - a), a});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

// The checks of one data row, in the order the messages name them; throws the first problem's
// InputError. Called only for a row the fast pass of ParseCsv could not take.
[[noreturn]] void ParseRowSlowly(const std::string& path, std::string_view line, int number,
                                 const std::vector<std::string>& header, const std::vector<bool>& is_text) {
  const std::vector<Cell> cells = SplitCells(line);
  const std::size_t n = header.size();
  if (cells.size() != n) {
    const int col = cells.size() > n ? CharColumn(line, cells[n].offset) : CharColumn(line, line.size());
    std::string msg = "row has " + std::to_string(cells.size()) + " cells but the header has " +
                      std::to_string(n);
    if (line.find_first_of(";\t") != std::string_view::npos) msg += kDelimiterHint;
    throw InputError(path, number, col, "", msg);
  }
  for (std::size_t c = 0; c < n; ++c) {
    const Cell& cell = cells[c];
    const int col = CharColumn(line, cell.offset);
    const std::string& name = header[c];
    if (cell.text.empty()) throw InputError(path, number, col, "", "empty cell in column '" + name + "'");
    if (is_text[c]) {
      // The characters FormatCsv refuses in a text cell: a cell it could not write back.
      const std::size_t odd = cell.text.find_first_of(";\t\"");
      if (odd != std::string_view::npos) {
        throw InputError(path, number, CharColumn(line, cell.offset + odd), "",
                         "text cell in column '" + name + "' holds ';', a tab or a quote");
      }
      continue;
    }
    double v = 0;
    const std::string shown(cell.text);
    switch (ParseNumberStatus(cell.text, &v)) {
      case NumberStatus::kOk:
        break;
      case NumberStatus::kNonFinite:
        throw InputError(path, number, col, "", "non-finite value '" + shown + "' in column '" + name + "'");
      case NumberStatus::kOutOfRange:
        throw InputError(path, number, col, "", "number '" + shown + "' out of range in column '" + name + "'");
      case NumberStatus::kNotANumber: {
        std::string msg = "not a number: '" + shown + "' in column '" + name + "'";
        if (shown.find_first_of(";\t") != std::string::npos) msg += kDelimiterHint;
        throw InputError(path, number, col, "", msg);
      }
    }
  }
  throw std::logic_error("ParseCsv: " + path + ":" + std::to_string(number) +
                         ": the fast pass refused a row the full checks accept");
}

bool IsMetaKeyChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-';
}

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  for (const auto& x : v) {
    if (x == s) return true;
  }
  return false;
}

void CheckName(const std::string& name, const char* what) {
  if (name.empty()) throw std::invalid_argument(std::string("FormatCsv: empty ") + what);
  if (name.find_first_of(",;\t\r\n\"") != std::string::npos || Trim(name) != name) {
    throw std::invalid_argument(std::string("FormatCsv: ") + what + " '" + name +
                                "' would not read back");
  }
}

std::string FormatMetadata(const std::vector<std::pair<std::string, std::string>>& metadata) {
  std::string out;
  std::set<std::string> seen;
  for (const auto& [key, value] : metadata) {
    if (key.empty()) throw std::invalid_argument("FormatCsv: empty metadata key");
    for (char c : key) {
      if (!IsMetaKeyChar(c)) throw std::invalid_argument("FormatCsv: bad metadata key '" + key + "'");
    }
    if (!seen.insert(key).second) throw std::invalid_argument("FormatCsv: duplicate metadata key '" + key + "'");
    if (value.find_first_of("\r\n") != std::string::npos || Trim(value) != value) {
      throw std::invalid_argument("FormatCsv: metadata value of '" + key + "' would not read back");
    }
    out += "# " + key + ":";
    if (!value.empty()) out += " " + value;
    out += "\n";
  }
  return out;
}

}  // namespace

std::string FormatNumber(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("FormatNumber: value is not finite");
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  if (ec != std::errc()) throw std::invalid_argument("FormatNumber: to_chars failed");
  return std::string(buf, end);
}

bool ParseNumber(std::string_view text, double* value) {
  return ParseNumberStatus(text, value) == NumberStatus::kOk;
}

bool CsvTable::Has(const std::string& column) const { return Contains(header, column); }

const std::vector<double>& CsvTable::Column(const std::string& column) const {
  const auto it = numbers.find(column);
  if (it != numbers.end()) return it->second;
  if (texts.count(column)) {
    throw InputError(path, header_line, 0, "", "column '" + column + "' holds text, not numbers");
  }
  throw InputError(path, header_line, 0, "", "missing column '" + column + "'");
}

const std::vector<std::string>& CsvTable::TextColumn(const std::string& column) const {
  const auto it = texts.find(column);
  if (it != texts.end()) return it->second;
  if (numbers.count(column)) {
    throw InputError(path, header_line, 0, "", "column '" + column + "' is not a text column");
  }
  throw InputError(path, header_line, 0, "", "missing column '" + column + "'");
}

std::optional<std::string> CsvTable::Meta(const std::string& key) const {
  for (const auto& [k, v] : metadata) {
    if (k == key) return v;
  }
  return std::nullopt;
}

int CsvTable::MetaLine(const std::string& key) const {
  for (std::size_t i = 0; i < metadata.size(); ++i) {
    if (metadata[i].first == key) return i < metadata_line.size() ? metadata_line[i] : 0;
  }
  return 0;
}

CsvTable ReadCsv(const std::string& path, const CsvReadOptions& options) {
  const std::string bytes = ReadFileBytes(path);
  return ParseCsv(path, bytes, options);
}

CsvTable ParseCsv(const std::string& path, std::string_view content, const CsvReadOptions& options) {
  CsvTable table;
  table.path = path;
  if (content.substr(0, kBom.size()) == kBom) content.remove_prefix(kBom.size());

  // Lines, without their LF or CRLF ends.
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < content.size();) {
    std::size_t nl = content.find('\n', start);
    if (nl == std::string_view::npos) nl = content.size();
    std::string_view line = content.substr(start, nl - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = nl + 1;
  }
  while (!lines.empty() && IsBlank(lines.back())) lines.pop_back();
  if (lines.empty()) throw InputError(path, 0, 0, "", "empty file");

  // The per-line UTF-8, BOM and carriage-return checks only where the whole file says they can
  // find something: plain ASCII holds neither invalid UTF-8 nor a BOM.
  const bool non_ascii = HasNonAscii(content);
  const bool any_cr = content.find('\r') != std::string_view::npos;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int number = static_cast<int>(i) + 1;
    if (non_ascii) {
      const std::size_t bad = FindInvalidUtf8(lines[i]);
      if (bad != std::string_view::npos) {
        throw InputError(path, number, CharColumn(lines[i], bad), "", "invalid UTF-8");
      }
    }
    if (any_cr) {
      const std::size_t cr = lines[i].find('\r');
      if (cr != std::string_view::npos) {
        throw InputError(path, number, CharColumn(lines[i], cr), "",
                         "carriage return inside a line (line ends must be LF or CRLF)");
      }
    }
    if (non_ascii) {
      // A second BOM (files concatenated or saved twice) would glue U+FEFF to a column name.
      const std::size_t bom = lines[i].find(kBom);
      if (bom != std::string_view::npos) {
        throw InputError(path, number, CharColumn(lines[i], bom), "",
                         "byte order mark (U+FEFF) inside the file: only one, at the very start, is allowed");
      }
    }
    if (IsBlank(lines[i])) throw InputError(path, number, 0, "", "blank line");
  }

  std::size_t i = 0;
  for (; i < lines.size() && lines[i].front() == '#'; ++i) {
    const std::string_view line = lines[i];
    const int number = static_cast<int>(i) + 1;
    std::size_t k = 1;
    while (k < line.size() && line[k] == ' ') ++k;
    const std::size_t key_start = k;
    while (k < line.size() && IsMetaKeyChar(line[k])) ++k;
    if (k == key_start || k >= line.size() || line[k] != ':') {
      throw InputError(path, number, CharColumn(line, k), "",
                       "malformed metadata line: expected '# key: value'");
    }
    const std::string key(line.substr(key_start, k - key_start));
    const std::string value(Trim(line.substr(k + 1)));
    const int first = table.MetaLine(key);
    if (first > 0) {
      throw InputError(path, number, CharColumn(line, key_start), "",
                       "duplicate metadata key '" + key + "' (first on line " + std::to_string(first) + ")");
    }
    table.metadata.emplace_back(key, value);
    table.metadata_line.push_back(number);
  }
  if (i == lines.size()) throw InputError(path, 0, 0, "", "no header row");

  // Header.
  const std::string_view head = lines[i];
  table.header_line = static_cast<int>(i) + 1;
  const std::size_t other = head.find_first_of(";\t");
  if (other != std::string_view::npos) {
    throw InputError(path, table.header_line, CharColumn(head, other), "",
                     std::string("wrong delimiter: found ") + (head[other] == ';' ? "';'" : "a tab") +
                         " in the header; columns must be separated by ','");
  }
  const std::vector<Cell> names = SplitCells(head);
  for (std::size_t c = 0; c < names.size(); ++c) {
    const int col = CharColumn(head, names[c].offset);
    if (names[c].text.empty()) throw InputError(path, table.header_line, col, "", "empty column name");
    // "# ..." at the start of a line is metadata: such a name would not survive a write and re-read.
    if (names[c].text.front() == '#') {
      throw InputError(path, table.header_line, col, "", "a column name must not start with '#'");
    }
    if (names[c].text.find('"') != std::string_view::npos) {
      throw InputError(path, table.header_line, col, "", "quoted fields are not supported");
    }
    const std::string name(names[c].text);
    for (std::size_t p = 0; p < c; ++p) {
      if (table.header[p] == name) {
        throw InputError(path, table.header_line, col, "",
                         "duplicate column '" + name + "' (also column " + std::to_string(p + 1) + ")");
      }
    }
    table.header.push_back(name);
  }
  for (const auto& r : options.required) {
    if (!table.Has(r)) throw InputError(path, table.header_line, 0, "", "missing required column '" + r + "'");
  }
  std::vector<bool> is_text(table.header.size());
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    is_text[c] = Contains(options.text_columns, table.header[c]);
    if (is_text[c]) {
      table.texts[table.header[c]];
    } else {
      table.numbers[table.header[c]];
    }
  }
  std::vector<std::vector<double>*> num(table.header.size(), nullptr);
  std::vector<std::vector<std::string>*> txt(table.header.size(), nullptr);
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    if (is_text[c]) {
      txt[c] = &table.texts[table.header[c]];
    } else {
      num[c] = &table.numbers[table.header[c]];
    }
  }

  // Rows: a fast pass per row that only splits and converts; a row it cannot take as it is goes
  // through ParseRowSlowly, which finds the problem and throws the message naming it.
  const std::size_t n = table.header.size();
  const std::size_t data_rows = lines.size() - i - 1;
  table.row_line.reserve(data_rows);
  for (std::size_t c = 0; c < n; ++c) {
    if (num[c]) num[c]->reserve(data_rows);
    if (txt[c]) txt[c]->reserve(data_rows);
  }
  for (++i; i < lines.size(); ++i) {
    const std::string_view line = lines[i];
    const char* p = line.data();
    const char* const end = p + line.size();
    bool ok = true;
    for (std::size_t c = 0; c < n && ok; ++c) {
      const bool last = c + 1 == n;
      const auto* comma = static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(end - p)));
      if (last ? comma != nullptr : comma == nullptr) {
        ok = false;
        break;
      }
      const char* a = p;
      const char* b = last ? end : comma;
      while (a < b && *a == ' ') ++a;
      while (b > a && b[-1] == ' ') --b;
      const std::string_view cell(a, static_cast<std::size_t>(b - a));
      if (cell.empty()) {
        ok = false;
      } else if (is_text[c]) {
        ok = cell.find_first_of(";\t\"") == std::string_view::npos;
        if (ok) txt[c]->emplace_back(cell);
      } else {
        double v = 0;
        ok = ParseTrimmedNumber(cell, &v) == NumberStatus::kOk;
        if (ok) num[c]->push_back(v);
      }
      p = last ? end : comma + 1;
    }
    if (!ok) ParseRowSlowly(path, line, static_cast<int>(i) + 1, table.header, is_text);
    table.row_line.push_back(static_cast<int>(i) + 1);
  }
  if (table.rows() < options.min_rows) {
    throw InputError(path, table.header_line, 0, "",
                     table.rows() == 0 ? std::string("no data rows after the header")
                                       : "only " + std::to_string(table.rows()) + " data rows, need at least " +
                                             std::to_string(options.min_rows));
  }
  return table;
}

std::string FormatCsv(const std::vector<std::pair<std::string, std::string>>& metadata,
                      const std::vector<std::string>& header, const std::vector<std::vector<double>>& columns) {
  if (header.empty()) throw std::invalid_argument("FormatCsv: no columns");
  if (header.size() != columns.size()) throw std::invalid_argument("FormatCsv: header and columns differ in size");
  std::set<std::string> seen;
  for (const auto& h : header) {
    CheckName(h, "column name");
    if (!seen.insert(h).second) throw std::invalid_argument("FormatCsv: duplicate column '" + h + "'");
  }
  const std::size_t rows = columns.front().size();
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c].size() != rows) throw std::invalid_argument("FormatCsv: column '" + header[c] + "' has another length");
  }
  std::string out = FormatMetadata(metadata);
  for (std::size_t c = 0; c < header.size(); ++c) out += (c ? "," : "") + header[c];
  out += "\n";
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c) out += ',';
      out += FormatNumber(columns[c][r]);
    }
    out += '\n';
  }
  return out;
}

std::string FormatCsv(const CsvTable& table) {
  if (table.header.empty()) throw std::invalid_argument("FormatCsv: no columns");
  std::string out = FormatMetadata(table.metadata);
  std::vector<const std::vector<double>*> num;
  std::vector<const std::vector<std::string>*> txt;
  std::set<std::string> seen;
  std::size_t rows = 0;
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const std::string& h = table.header[c];
    CheckName(h, "column name");
    if (!seen.insert(h).second) throw std::invalid_argument("FormatCsv: duplicate column '" + h + "'");
    const auto n = table.numbers.find(h);
    const auto t = table.texts.find(h);
    if ((n == table.numbers.end()) == (t == table.texts.end())) {
      throw std::invalid_argument("FormatCsv: column '" + h + "' must be either numeric or text");
    }
    num.push_back(n == table.numbers.end() ? nullptr : &n->second);
    txt.push_back(t == table.texts.end() ? nullptr : &t->second);
    const std::size_t len = num.back() ? num.back()->size() : txt.back()->size();
    if (c == 0) rows = len;
    if (len != rows) throw std::invalid_argument("FormatCsv: column '" + h + "' has another length");
    out += (c ? "," : "") + h;
  }
  out += "\n";
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < table.header.size(); ++c) {
      if (c) out += ',';
      if (num[c]) {
        out += FormatNumber((*num[c])[r]);
      } else {
        CheckName((*txt[c])[r], "text cell");
        out += (*txt[c])[r];
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace wmrid
