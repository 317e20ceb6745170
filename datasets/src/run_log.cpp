#include "wmrid/datasets/run_log.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

const char* const kRequired[] = {"t_s", "wheel_left_rad", "wheel_right_rad", "current_left_A", "current_right_A"};
const char* const kDac[] = {"dac_left_V", "dac_right_V"};
const char* const kDesired[] = {"s_d_m", "psi_d_rad", "u1_d_mps", "u6_d_radps"};
const char* const kReserved[] = {"format", "robot", "trajectory", "controller", "control_period_s",
                                 "seed", "synthetic", "load_present"};

// The columns with a field of their own in RunLog.
bool IsStandardColumn(const std::string& name) {
  for (const char* c : kRequired) {
    if (name == c) return true;
  }
  for (const char* c : kDac) {
    if (name == c) return true;
  }
  for (const char* c : kDesired) {
    if (name == c) return true;
  }
  return name == "swing_rad";
}

bool IsReserved(const std::string& key) {
  for (const char* k : kReserved) {
    if (key == k) return true;
  }
  return false;
}

// The columns of a log in file order, with their names.
std::vector<std::pair<const char*, const std::vector<double>*>> Columns(const RunLog& log) {
  std::vector<std::pair<const char*, const std::vector<double>*>> c = {
      {"t_s", &log.t_s},
      {"wheel_left_rad", &log.wheel_left_rad},
      {"wheel_right_rad", &log.wheel_right_rad}};
  if (log.has_dac()) {
    c.emplace_back("dac_left_V", &log.dac_left_V);
    c.emplace_back("dac_right_V", &log.dac_right_V);
  }
  c.emplace_back("current_left_A", &log.current_left_A);
  c.emplace_back("current_right_A", &log.current_right_A);
  if (!log.swing_rad.empty()) c.emplace_back("swing_rad", &log.swing_rad);
  if (!log.s_d_m.empty()) {
    c.emplace_back("s_d_m", &log.s_d_m);
    c.emplace_back("psi_d_rad", &log.psi_d_rad);
    c.emplace_back("u1_d_mps", &log.u1_d_mps);
    c.emplace_back("u6_d_radps", &log.u6_d_radps);
  }
  for (const auto& [name, values] : log.extra_columns) c.emplace_back(name.c_str(), &values);
  return c;
}

}  // namespace

const std::vector<double>* RunLog::Extra(const std::string& name) const {
  for (const auto& [n, values] : extra_columns) {
    if (n == name) return &values;
  }
  return nullptr;
}

void RequireDac(const RunLog& log, const std::string& what) {
  if (log.has_dac()) return;
  throw InputError(log.path, 0, 0, "dac_left_V",
                   "the log is current-only (no dac_left_V, dac_right_V columns), but " + what +
                       " needs the commanded voltages");
}

void CheckRunLogTimes(const std::string& path, const std::vector<double>& t_s, const std::vector<int>& row_line,
                      double period_s) {
  const double T = period_s;
  for (std::size_t i = 1; i < t_s.size(); ++i) {
    const double dt = t_s[i] - t_s[i - 1];
    if (dt > 0 && std::abs(dt - T) <= kRunLogPeriodTolerance * T) continue;
    const int line = i < row_line.size() ? row_line[i] : 0;
    const std::string step = "t_s " + FormatNumber(t_s[i]) + " after " + FormatNumber(t_s[i - 1]);
    if (!(dt > 0)) throw InputError(path, line, 0, "", "t_s not strictly increasing: " + step);
    if (dt > 1.5 * T) {
      throw InputError(path, line, 0, "",
                       "gap in t_s: " + step + " (" + FormatNumber(dt / T) + " control periods of " +
                           FormatNumber(T) + " s)");
    }
    throw InputError(path, line, 0, "",
                     "mismatched control period: " + step + ", step " + FormatNumber(dt) +
                         " s but control_period_s is " + FormatNumber(T));
  }
}

RunLogHeader ReadRunLogHeader(const CsvTable& t) {
  const std::string& path = t.path;
  RunLogHeader log;
  const auto meta_error = [&](const char* key, const std::string& message) {
    return InputError(path, t.MetaLine(key), 0, "", message);
  };
  const auto format = t.Meta("format");
  if (!format) throw InputError(path, 0, 0, "", std::string("missing metadata '# format: ") + kRunLogFormat + "'");
  if (*format != kRunLogFormat) {
    throw meta_error("format", "unsupported format '" + *format + "' (expected '" + kRunLogFormat + "')");
  }
  const auto period = t.Meta("control_period_s");
  if (!period) throw InputError(path, 0, 0, "", "missing metadata 'control_period_s'");
  if (!ParseNumber(*period, &log.control_period_s) || !(log.control_period_s > 0)) {
    throw meta_error("control_period_s", "control_period_s must be a positive number, got '" + *period + "'");
  }
  // The parameter schema's domain of control.period_s (models/params.hpp): a subnormal or huge
  // period would make every step ratio below overflow.
  if (!(log.control_period_s >= 1e-5 && log.control_period_s <= 100)) {
    throw meta_error("control_period_s", "control_period_s must be between 1e-05 and 100 s, got '" + *period + "'");
  }
  if (const auto seed = t.Meta("seed")) {
    const char* end = seed->data() + seed->size();
    const auto [ptr, ec] = std::from_chars(seed->data(), end, log.seed);
    if (seed->empty() || ec != std::errc() || ptr != end) {
      throw meta_error("seed", "seed must be an unsigned integer, got '" + *seed + "'");
    }
  }
  if (const auto load = t.Meta("load_present")) {
    if (*load == "1" || *load == "true") {
      log.load_present = true;
    } else if (*load == "0" || *load == "false") {
      log.load_present = false;
    } else {
      throw meta_error("load_present", "load_present must be 0, 1, true or false, got '" + *load + "'");
    }
  }
  log.robot = t.Meta("robot").value_or("");
  log.trajectory = t.Meta("trajectory").value_or("");
  log.controller = t.Meta("controller").value_or("");
  log.synthetic_note = t.Meta("synthetic").value_or("");
  for (const auto& kv : t.metadata) {
    if (!IsReserved(kv.first)) log.extra_metadata.push_back(kv);
  }

  return log;
}

RunLog ReadRunLog(const std::string& path) {
  CsvReadOptions options;
  options.required.assign(std::begin(kRequired), std::end(kRequired));
  CsvTable t = ReadCsv(path, options);

  RunLog log;
  log.path = path;
  {
    RunLogHeader h = ReadRunLogHeader(t);
    log.robot = std::move(h.robot);
    log.trajectory = std::move(h.trajectory);
    log.controller = std::move(h.controller);
    log.synthetic_note = std::move(h.synthetic_note);
    log.control_period_s = h.control_period_s;
    log.seed = h.seed;
    log.load_present = h.load_present;
    log.extra_metadata = std::move(h.extra_metadata);
  }

  int desired = 0;
  std::string missing;
  for (const char* d : kDesired) {
    if (t.Has(d)) {
      ++desired;
    } else {
      missing += (missing.empty() ? "'" : ", '") + std::string(d) + "'";
    }
  }
  const bool dac_l = t.Has(kDac[0]), dac_r = t.Has(kDac[1]);
  if (dac_l != dac_r) {
    throw InputError(path, t.header_line, 0, "",
                     std::string("missing required column '") + kDac[dac_l ? 1 : 0] +
                         "' (the DAC columns are both present or both absent)");
  }
  if (desired != 0 && desired != 4) {
    throw InputError(path, t.header_line, 0, "",
                     "desired trajectory columns must be all four or none: missing " + missing);
  }
  if (t.rows() < kRunLogMinRows) {
    throw InputError(path, t.header_line, 0, "",
                     "a run log needs at least " + std::to_string(kRunLogMinRows) + " rows, this one has " +
                         std::to_string(t.rows()));
  }

  // The columns move out of the table (Column() has checked that each exists and is numeric).
  const auto take = [&t](const char* name) { return std::move(const_cast<std::vector<double>&>(t.Column(name))); };
  log.t_s = take("t_s");
  log.wheel_left_rad = take("wheel_left_rad");
  log.wheel_right_rad = take("wheel_right_rad");
  if (dac_l) {
    log.dac_left_V = take("dac_left_V");
    log.dac_right_V = take("dac_right_V");
  }
  log.current_left_A = take("current_left_A");
  log.current_right_A = take("current_right_A");
  if (t.Has("swing_rad")) log.swing_rad = take("swing_rad");
  if (desired == 4) {
    log.s_d_m = take("s_d_m");
    log.psi_d_rad = take("psi_d_rad");
    log.u1_d_mps = take("u1_d_mps");
    log.u6_d_radps = take("u6_d_radps");
  }
  for (const auto& name : t.header) {
    if (!IsStandardColumn(name)) log.extra_columns.emplace_back(name, take(name.c_str()));
  }

  CheckRunLogTimes(path, log.t_s, t.row_line, log.control_period_s);
  return log;
}

std::vector<std::pair<std::string, std::string>> RunLogMetadata(const RunLogHeader& h) {
  if (!std::isfinite(h.control_period_s) || !(h.control_period_s > 0)) {
    throw std::invalid_argument("FormatRunLog: control_period_s must be positive");
  }
  std::vector<std::pair<std::string, std::string>> meta = {
      {"format", kRunLogFormat},
      {"robot", h.robot},
      {"trajectory", h.trajectory},
      {"controller", h.controller},
      {"control_period_s", FormatNumber(h.control_period_s)},
      {"seed", std::to_string(h.seed)},
      {"load_present", h.load_present ? "true" : "false"}};
  if (!h.synthetic_note.empty()) meta.emplace_back("synthetic", h.synthetic_note);
  for (const auto& kv : h.extra_metadata) {
    if (IsReserved(kv.first)) throw std::invalid_argument("FormatRunLog: extra metadata '" + kv.first + "' is reserved");
    meta.push_back(kv);
  }
  return meta;
}

std::string FormatRunLog(const RunLog& log) {
  const bool d0 = log.s_d_m.empty(), d1 = log.psi_d_rad.empty(), d2 = log.u1_d_mps.empty(), d3 = log.u6_d_radps.empty();
  if (!(d0 == d1 && d1 == d2 && d2 == d3)) {
    throw std::invalid_argument("FormatRunLog: desired trajectory columns must be all four or none");
  }
  if (log.dac_left_V.empty() != log.dac_right_V.empty()) {
    throw std::invalid_argument("FormatRunLog: the DAC columns must be both present or both absent");
  }
  for (const auto& kv : log.extra_columns) {
    if (IsStandardColumn(kv.first)) {
      throw std::invalid_argument("FormatRunLog: extra column '" + kv.first + "' has a standard column's name");
    }
  }
  const auto meta = RunLogMetadata(
      {log.robot, log.trajectory, log.controller, log.synthetic_note, log.control_period_s, log.seed, log.load_present,
       log.extra_metadata});
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;
  for (const auto& [name, values] : Columns(log)) {
    if (values->size() != log.t_s.size()) {
      throw std::invalid_argument(std::string("FormatRunLog: column '") + name + "' has another length");
    }
    header.emplace_back(name);
    columns.push_back(*values);
  }
  return FormatCsv(meta, header, columns);
}

void WriteRunLog(const std::string& path, const RunLog& log) { WriteFileAtomic(path, FormatRunLog(log)); }

}  // namespace wmrid
