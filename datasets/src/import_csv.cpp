// CSV sources of any layout for the importer (import.hpp): a delimiter, header rows, time in
// s/ms/us/ns or as sec + nsec columns. Cells may be quoted with '"' (the quotes are dropped; a
// quoted cell holds no delimiter); a space delimiter treats a run of spaces as one.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/import.hpp"

namespace wmrid {
namespace {

struct RawCell {
  std::string_view text;
  int column;  // 1-based character column in the line
};

std::vector<RawCell> Split(std::string_view line, char delimiter) {
  std::vector<RawCell> cells;
  std::size_t start = 0;
  if (delimiter == ' ') {
    while (start < line.size() && line[start] == ' ') ++start;
  }
  while (true) {
    std::size_t stop = line.find(delimiter, start);
    if (stop == std::string_view::npos) stop = line.size();
    std::size_t a = start, b = stop;
    while (a < b && (line[a] == ' ' || line[a] == '\t')) ++a;
    while (b > a && (line[b - 1] == ' ' || line[b - 1] == '\t')) --b;
    if (b - a >= 2 && line[a] == '"' && line[b - 1] == '"') ++a, --b;
    cells.push_back({line.substr(a, b - a), static_cast<int>(a) + 1});
    if (stop == line.size()) break;
    start = stop + 1;
    if (delimiter == ' ') {
      while (start < line.size() && line[start] == ' ') ++start;
      if (start == line.size()) break;
    }
  }
  return cells;
}

// The column index of `name` (a header name, or a 1-based number when there is no header).
int FindColumn(const std::string& path, int header_line, const std::vector<std::string>& header, const std::string& name,
               const std::string& key) {
  if (header.empty()) {
    char* end = nullptr;
    const long k = std::strtol(name.c_str(), &end, 10);
    if (end == name.c_str() || *end != '\0' || k < 1) {
      throw InputError(path, 0, 0, "", "the mapping's " + key + " names column '" + name +
                                           "', but the file has no header (header_line: 0): give its number from 1");
    }
    return static_cast<int>(k - 1);
  }
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  std::string list;
  for (const auto& h : header) list += (list.empty() ? "" : ", ") + h;
  throw InputError(path, header_line, 0, "", "no column '" + name + "' (named by the mapping's " + key + "); the header has: " + list);
}

}  // namespace

std::vector<ImportSignal> ReadCsvSignals(const ImportMapping& mapping, const std::vector<std::string>& paths) {
  std::vector<ImportSignal> out;
  for (std::size_t f = 0; f < mapping.files.size() && f < paths.size(); ++f) {
    const ImportCsvFile& spec = mapping.files[f];
    const std::string& path = paths[f];
    if (path.empty()) continue;
    std::string text = ReadFileBytes(path);
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
    std::vector<std::pair<int, std::string_view>> lines;  // 1-based number, text without line end
    {
      std::string_view all(text);
      int number = 1;
      for (std::size_t pos = 0; pos < all.size(); ++number) {
        std::size_t eol = all.find('\n', pos);
        if (eol == std::string_view::npos) eol = all.size();
        std::string_view line = all.substr(pos, eol - pos);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        lines.emplace_back(number, line);
        pos = eol + 1;
      }
    }
    std::vector<std::string> header;
    if (spec.header_line > 0) {
      if (static_cast<int>(lines.size()) < spec.header_line) {
        throw InputError(path, 0, 0, "", "the file has " + std::to_string(lines.size()) + " lines, the header is on line " +
                                             std::to_string(spec.header_line) + " (" + spec.key + ".header_line)");
      }
      for (const auto& c : Split(lines[static_cast<std::size_t>(spec.header_line - 1)].second, spec.delimiter)) {
        header.emplace_back(c.text);
      }
    }
    const auto col = [&](const std::string& name, const std::string& key) {
      return FindColumn(path, spec.header_line, header, name, key);
    };
    int time_col = -1, sec_col = -1, nsec_col = -1;
    if (!spec.time_column.empty()) {
      time_col = col(spec.time_column, spec.key + ".time.column");
    } else {
      sec_col = col(spec.time_sec_column, spec.key + ".time.sec");
      nsec_col = col(spec.time_nsec_column, spec.key + ".time.nsec");
    }
    std::vector<int> chan_col;
    for (const auto& c : spec.channels) chan_col.push_back(col(c.source, c.key + ".column"));
    const std::size_t first = out.size();
    for (const auto& c : spec.channels) {
      ImportSignal s;
      s.channel = c;
      s.samples.column = c.column;
      s.samples.source = path.substr(path.find_last_of('/') + 1) + ":" + c.source;
      s.samples.quantity = c.quantity;
      s.samples.side = c.side;
      s.samples.label_name = "line";
      out.push_back(std::move(s));
    }
    const std::size_t width = header.size();
    double last_t = -INFINITY;
    int last_line = 0;
    for (const auto& [number, line] : lines) {
      if (number < spec.data_line) continue;
      bool blank = true;
      for (char c : line) blank = blank && (c == ' ' || c == '\t');
      if (blank || line[0] == '#') continue;
      const std::vector<RawCell> cells = Split(line, spec.delimiter);
      if (width > 0 && cells.size() != width) {
        throw InputError(path, number, cells.back().column, "",
                         "row has " + std::to_string(cells.size()) + " cells but the header has " + std::to_string(width));
      }
      const auto cell = [&, number = number](int index, const std::string& what) {
        if (index >= static_cast<int>(cells.size())) {
          throw InputError(path, number, 0, "", "row has " + std::to_string(cells.size()) + " cells, no column " +
                                                    std::to_string(index + 1) + " (" + what + ")");
        }
        const RawCell& c = cells[static_cast<std::size_t>(index)];
        double v = 0;
        if (!ParseNumber(c.text, &v)) {
          throw InputError(path, number, c.column, "", "not a finite number: '" + std::string(c.text) + "' in column '" + what + "'");
        }
        return v;
      };
      double t = 0;
      if (time_col >= 0) {
        t = cell(time_col, spec.time_column) * spec.time_factor;
      } else {
        const double sec = cell(sec_col, spec.time_sec_column), nsec = cell(nsec_col, spec.time_nsec_column);
        t = sec + nsec * 1e-9;
      }
      if (!(t > last_t)) {
        throw InputError(path, number, 0, "", "time not strictly increasing: " + FormatNumber(t) + " s after " +
                                                  FormatNumber(last_t) + " s on line " + std::to_string(last_line));
      }
      last_t = t;
      last_line = number;
      for (std::size_t k = 0; k < spec.channels.size(); ++k) {
        QualityInput& q = out[first + k].samples;
        q.t_s.push_back(t);
        q.value.push_back(spec.channels[k].factor * cell(chan_col[k], spec.channels[k].source));
        q.label.push_back(number);
      }
    }
    if (last_line == 0) throw InputError(path, 0, 0, "", "no data rows (from line " + std::to_string(spec.data_line) + ")");
  }
  return out;
}

}  // namespace wmrid
