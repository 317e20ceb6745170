// The importer's run discovery, resampling and output (import.hpp).
#include "wmrid/datasets/import.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;

// Grid times within this fraction of a period of a source sample take that sample exactly.
constexpr double kSnap = 1e-9;

const char* MethodName(Resample r) { return r == Resample::kLinear ? "linear" : r == Resample::kHold ? "hold" : "mean"; }

// Values of (t, v) at the grid times g (increasing), all within [t.front(), t.back()].
std::vector<double> ResampleSignal(const std::vector<double>& t, const std::vector<double>& v, const std::vector<double>& g,
                                   double period, Resample method) {
  std::vector<double> out(g.size());
  const double snap = kSnap * period;
  std::size_t i = 0;  // t[i] <= g[k] + snap < t[i + 1] (or i the last)
  std::size_t lo = 0, hi = 0;  // the mean's window [lo, hi)
  for (std::size_t k = 0; k < g.size(); ++k) {
    while (i + 1 < t.size() && t[i + 1] <= g[k] + snap) ++i;
    const auto linear = [&] {
      if (std::abs(t[i] - g[k]) <= snap || i + 1 == t.size()) return v[i];
      const double a = (g[k] - t[i]) / (t[i + 1] - t[i]);
      return v[i] + a * (v[i + 1] - v[i]);
    };
    if (method == Resample::kHold) {
      out[k] = v[i];
    } else if (method == Resample::kLinear) {
      out[k] = linear();
    } else {
      while (lo < t.size() && t[lo] < g[k] - period / 2 - snap) ++lo;
      hi = std::max(hi, lo);
      while (hi < t.size() && t[hi] < g[k] + period / 2 - snap) ++hi;
      if (hi > lo) {
        double sum = 0;
        for (std::size_t j = lo; j < hi; ++j) sum += v[j];
        out[k] = sum / static_cast<double>(hi - lo);
      } else {
        out[k] = linear();
      }
    }
  }
  return out;
}

bool MatchPattern(const std::string& pattern, const std::string& name, std::string* run) {
  const auto at = pattern.find("{run}");
  const std::string pre = pattern.substr(0, at), post = pattern.substr(at + 5);
  if (name.size() <= pre.size() + post.size()) return false;
  if (name.compare(0, pre.size(), pre) != 0 || name.compare(name.size() - post.size(), post.size(), post) != 0) return false;
  *run = name.substr(pre.size(), name.size() - pre.size() - post.size());
  return true;
}

std::string Substitute(const std::string& pattern, const std::string& run) {
  std::string s = pattern;
  s.replace(s.find("{run}"), 5, run);
  return s;
}

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

struct FoundRun {
  std::string name, folder;
  std::vector<std::string> paths;  // CSV: one per mapping file ("" when an optional one is absent); bag: one
  std::vector<std::string> notes;
};

std::vector<FoundRun> FindRuns(const ImportMapping& m, const std::string& in) {
  std::error_code ec;
  if (!fs::exists(in, ec)) throw InputError(in, 0, 0, "", "no such file or folder");
  std::vector<fs::path> files;
  if (fs::is_directory(in, ec)) {
    for (fs::recursive_directory_iterator it(in, ec), end; it != end && !ec; it.increment(ec)) {
      if (it->is_regular_file(ec)) files.push_back(it->path());
    }
    if (ec) throw InputError(in, 0, 0, "", "cannot list the folder: " + ec.message());
  } else {
    files.push_back(in);
  }
  std::sort(files.begin(), files.end());
  std::vector<FoundRun> runs;
  for (const auto& f : files) {
    const std::string name = f.filename().string();
    FoundRun r;
    r.folder = f.parent_path().filename().string();
    if (r.folder.empty() || r.folder == ".") r.folder = fs::absolute(f).parent_path().filename().string();
    if (m.bag) {
      const std::string ext = f.extension().string();
      if (ext != ".db3" && ext != ".mcap") continue;
      r.name = f.stem().string();
      r.paths.push_back(f.string());
    } else {
      std::string id;
      if (!MatchPattern(m.files[0].pattern, name, &id)) continue;
      r.name = r.folder + "_" + id;
      r.paths.push_back(f.string());
      for (std::size_t k = 1; k < m.files.size(); ++k) {
        const fs::path other = f.parent_path() / Substitute(m.files[k].pattern, id);
        if (fs::is_regular_file(other, ec)) {
          r.paths.push_back(other.string());
        } else if (m.files[k].optional) {
          r.paths.emplace_back();
          std::set<std::string> cols;
          for (const auto& c : m.files[k].channels) cols.insert(c.column);
          r.notes.push_back(other.filename().string() + " is absent: imported without its columns (" +
                            Join(std::vector<std::string>(cols.begin(), cols.end()), ", ") + ")");
        } else {
          throw InputError(other.string(), 0, 0, "", "missing: the mapping's " + m.files[k].key + " ('" +
                                                         m.files[k].pattern + "') is required for run '" + r.name + "'");
        }
      }
    }
    runs.push_back(std::move(r));
  }
  if (runs.empty()) {
    throw InputError(in, 0, 0, "", m.bag ? "no .db3 or .mcap file found"
                                         : "no file matching '" + m.files[0].pattern + "' (the mapping's csv.files[0].name) found");
  }
  return runs;
}

}  // namespace

RunLog ResampleRun(const ImportMapping& m, const std::string& run, const std::vector<ImportSignal>& signals) {
  const double T = m.period_s;
  double t0 = -INFINITY, t1 = INFINITY;
  std::vector<const ImportSignal*> present;
  for (const auto& s : signals) {
    if (s.samples.t_s.empty()) continue;
    present.push_back(&s);
    t0 = std::max(t0, s.samples.t_s.front());
    t1 = std::min(t1, s.samples.t_s.back());
  }
  if (present.empty() || !(t1 - t0 >= (kRunLogMinRows - 1) * T * (1 - kSnap))) {
    throw InputError(run, 0, 0, "", "the channels share no time range of " + std::to_string(kRunLogMinRows) + " samples at " +
                                        FormatNumber(T) + " s (common range " +
                                        (present.empty() ? std::string("empty") : FormatNumber(t0) + " to " + FormatNumber(t1)) + " s)");
  }
  const auto n = static_cast<std::size_t>(std::floor((t1 - t0) / T * (1 + kSnap) + kSnap)) + 1;
  std::vector<double> g(n);
  RunLog log;
  log.path = run;
  log.control_period_s = T;
  log.t_s.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    g[k] = std::min(t0 + static_cast<double>(k) * T, t1);
    log.t_s[k] = static_cast<double>(k) * T;
  }
  std::map<std::string, std::vector<double>> columns;
  std::vector<std::string> extra_order;
  for (const ImportSignal* s : present) {
    std::vector<double> v = ResampleSignal(s->samples.t_s, s->samples.value, g, T, s->channel.resample);
    if (s->channel.integrate) {
      std::vector<double> angle(n, 0.0);
      for (std::size_t k = 1; k < n; ++k) angle[k] = angle[k - 1] + 0.5 * T * (v[k - 1] + v[k]);
      v = std::move(angle);
    }
    columns[s->samples.column] = std::move(v);
    extra_order.push_back(s->samples.column);
  }
  const auto take = [&](const std::string& name, std::vector<double>* dst) {
    const auto it = columns.find(name);
    if (it == columns.end()) return false;
    *dst = std::move(it->second);
    columns.erase(it);
    return true;
  };
  for (const char* side : {"left", "right"}) {
    const bool left = std::string(side) == "left";
    if (!take(std::string("wheel_") + side + "_rad", left ? &log.wheel_left_rad : &log.wheel_right_rad))
      throw InputError(run, 0, 0, "", std::string("no samples of the ") + side + " wheel (angle or speed)");
    if (!take(std::string("current_") + side + "_A", left ? &log.current_left_A : &log.current_right_A))
      throw InputError(run, 0, 0, "", std::string("no samples of the ") + side + " current");
  }
  const bool dl = take("dac_left_V", &log.dac_left_V), dr = take("dac_right_V", &log.dac_right_V);
  if (dl != dr) throw InputError(run, 0, 0, "", "the DAC voltage of one side only: a log has both or none");
  take("swing_rad", &log.swing_rad);
  for (const auto& name : extra_order) {
    const auto it = columns.find(name);
    if (it != columns.end()) log.extra_columns.emplace_back(name, std::move(it->second));
  }
  return log;
}

ImportResult ImportRuns(const ImportRequest& request) {
  ImportResult result;
  result.mapping = ReadImportMapping(request.mapping_path);
  const ImportMapping& m = result.mapping;
  std::string methods;
  for (const auto& f : m.files)
    for (const auto& c : f.channels) methods += (methods.empty() ? "" : ", ") + c.column + " " + (c.integrate ? "linear+trapezoid" : MethodName(c.resample));
  for (const auto& t : m.topics)
    for (const auto& c : t.channels) methods += (methods.empty() ? "" : ", ") + c.column + " " + (c.integrate ? "linear+trapezoid" : MethodName(c.resample));
  for (FoundRun& found : FindRuns(m, request.in_path)) {
    ImportedRun run;
    run.name = found.name;
    run.folder = found.folder;
    run.notes = found.notes;
    for (const auto& p : found.paths)
      if (!p.empty()) run.sources.push_back(p);
    run.signals = m.bag ? ReadBagSignals(m, found.paths[0], &run.notes) : ReadCsvSignals(m, found.paths);
    std::vector<QualityInput> q;
    for (const auto& s : run.signals) q.push_back(s.samples);
    run.quality = AssessQuality(run.name, q);
    run.log = ResampleRun(m, run.name, run.signals);
    // What the common time range cut from each channel's source.
    double t0 = -INFINITY, t1 = INFINITY;
    for (const auto& s : run.signals) {
      if (s.samples.t_s.empty()) continue;
      t0 = std::max(t0, s.samples.t_s.front());
      t1 = std::min(t1, s.samples.t_s.back());
    }
    const double end = t0 + run.log.t_s.back();
    std::set<std::string> cut_noted;
    for (const auto& s : run.signals) {
      if (s.samples.t_s.empty()) continue;
      const double before = t0 - s.samples.t_s.front(), after = s.samples.t_s.back() - end;
      const std::string src = s.samples.source.substr(0, s.samples.source.rfind(':'));
      if ((before > m.period_s || after > m.period_s) && cut_noted.insert(src).second) {
        run.notes.push_back(src + ": " + FormatNumber(std::round(before * 1000) / 1000) + " s before and " +
                            FormatNumber(std::round(after * 1000) / 1000) +
                            " s after the time range common to all channels are not in the log");
      }
    }
    run.quality.notes = run.notes;
    RunLog& log = run.log;
    log.robot = m.robot;
    log.extra_metadata.emplace_back("source", Join(run.sources, " "));
    log.extra_metadata.emplace_back("mapping", m.path);
    if (!m.robot_description.empty()) log.extra_metadata.emplace_back("robot_description", m.robot_description);
    if (!m.folder_metadata.empty()) log.extra_metadata.emplace_back(m.folder_metadata, run.folder);
    // The geometry under the names LogGeometry (wmrid score) reads.
    if (m.wheel_radius_m > 0) log.extra_metadata.emplace_back("wheel_radius_m", FormatNumber(m.wheel_radius_m));
    if (m.wheel_separation_m > 0) log.extra_metadata.emplace_back("half_track_m", FormatNumber(m.wheel_separation_m / 2));
    for (const auto& kv : m.metadata) log.extra_metadata.push_back(kv);
    log.extra_metadata.emplace_back("source_start_s", FormatNumber(t0));
    log.extra_metadata.emplace_back("resampling", methods);
    if (!run.notes.empty()) log.extra_metadata.emplace_back("import_notes", Join(run.notes, "; "));
    result.runs.push_back(std::move(run));
  }
  return result;
}

void WriteImportedRuns(const ImportRequest& request, ImportResult* result) {
  std::error_code ec;
  fs::create_directories(request.out_dir, ec);
  if (!fs::is_directory(request.out_dir, ec)) throw InputError(request.out_dir, 0, 0, "", "cannot create the output folder");
  std::set<std::string> names;
  std::vector<std::string> outs;
  for (const auto& run : result->runs) {
    if (!names.insert(run.name).second) {
      throw InputError(request.in_path, 0, 0, "", "two runs are named '" + run.name + "': the outputs would collide");
    }
    const std::string out = (fs::path(request.out_dir) / (run.name + ".csv")).string();
    for (const auto& r : result->runs) {
      for (const auto& src : r.sources) {
        if (fs::exists(out, ec) && fs::equivalent(out, src, ec)) {
          throw InputError(out, 0, 0, "", "would overwrite the input " + src + ": choose another --out folder");
        }
      }
    }
    if (fs::exists(request.mapping_path, ec) && fs::exists(out, ec) && fs::equivalent(out, request.mapping_path, ec))
      throw InputError(out, 0, 0, "", "would overwrite the mapping file");
    outs.push_back(out);
  }
  // Formatted before the first write, so a log that would not format leaves nothing behind.
  std::vector<std::string> texts;
  for (const auto& run : result->runs) texts.push_back(FormatRunLog(run.log));
  for (std::size_t i = 0; i < outs.size(); ++i) WriteFileAtomic(outs[i], texts[i]);
  result->written = outs;
}

std::string FormatImportJson(const ImportResult& r) {
  std::string out = "{\"mapping\":" + JsonString(r.mapping.path) + ",\"runs\":[";
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    const auto& run = r.runs[i];
    out += (i ? "," : "") + std::string("{\"name\":") + JsonString(run.name) +
           ",\"out\":" + (i < r.written.size() ? JsonString(r.written[i]) : "null") +
           ",\"rows\":" + std::to_string(run.log.size()) + ",\"period_s\":" + FormatNumber(run.log.control_period_s) +
           ",\"folder\":" + JsonString(run.folder) + ",\"sources\":[";
    for (std::size_t k = 0; k < run.sources.size(); ++k) out += (k ? "," : "") + JsonString(run.sources[k]);
    out += "],\"notes\":[";
    for (std::size_t k = 0; k < run.notes.size(); ++k) out += (k ? "," : "") + JsonString(run.notes[k]);
    out += "],\"quality\":" + FormatQualityJson(run.quality) + "}";
  }
  return out + "]}";
}

}  // namespace wmrid
