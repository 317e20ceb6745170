#include "compare_output.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/report/plot.hpp"

namespace wmrid::app {
namespace fs = std::filesystem;

void PrepareOutputFolder(const std::string& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw InputError(folder, 0, 0, "", "cannot create the output folder: " + ec.message());
  const fs::path probe = fs::path(folder) / ".wmrid-write-probe";
  {
    std::ofstream f(probe);
    if (!f || !(f << "x") || !f.flush()) {
      throw InputError(folder, 0, 0, "", "the output folder is not writable");
    }
  }
  fs::remove(probe, ec);
}

namespace {

const ParamSet kSets[] = {ParamSet::kBefore, ParamSet::kAfter, ParamSet::kOracle};

std::string Row(const CompareRun& r) {
  char b[256];
  const auto& x = r.indices;
  std::snprintf(b, sizeof b, "  %-5s %-7s %8.2f %8.2f %8.2f | %8.2f %8.2f %8.2f | %8.2f %8.2f %8.2f | %8.2f %8.2f %8.2f\n",
                r.controller.c_str(), ParamSetName(r.params), 1e3 * x.path_length_m.rms, 1e3 * x.path_length_m.max,
                1e3 * x.path_length_m.ss, 1e3 * x.forward_speed_mps.rms, 1e3 * x.forward_speed_mps.max,
                1e3 * x.forward_speed_mps.ss, 1e3 * x.heading_rad.rms, 1e3 * x.heading_rad.max, 1e3 * x.heading_rad.ss,
                1e3 * x.yaw_rate_radps.rms, 1e3 * x.yaw_rate_radps.max, 1e3 * x.yaw_rate_radps.ss);
  return b;
}

std::string Ratio(double a, double b) {
  char buf[32];
  if (!(b > 0)) return "n/a";
  std::snprintf(buf, sizeof buf, "%.2f", a / b);
  return buf;
}

}  // namespace

std::string FormatCompareTables(const CompareResult& r, const CompareOptions& o, const CompareSources& s) {
  std::ostringstream os;
  os << "Tracking on the plant " << s.plant << (s.plant_is_model ? " (an identified MODEL, not the robot: "
                                                                   "the before/after differences are predictions)" : "")
     << "\n  before = controllers built from " << s.before << "\n  after  = controllers built from " << s.after
     << "\n  oracle = controllers built from the plant's own parameters (the best these controllers can do)\n"
     << "  same seeds for the three; errors from dead reckoning of the logged encoder angles (thesis Tables 8.1-8.4)\n";
  for (const auto& t : o.trajectories) {
    os << "\n" << t << "              path length [mm]       |   forward speed [mm/s]     |      heading [mrad]        |    yaw rate [mrad/s]\n"
       << "  ctrl  params       RMS      max       ss |      RMS      max       ss |      RMS      max       ss |      RMS      max       ss\n";
    for (const auto& c : o.controllers)
      for (ParamSet p : kSets)
        if (const CompareRun* run = r.Find(t, c, p)) os << Row(*run);
    os << "  RMS path error ratios:";
    for (const auto& c : o.controllers) {
      const CompareRun* b = r.Find(t, c, ParamSet::kBefore);
      const CompareRun* a = r.Find(t, c, ParamSet::kAfter);
      const CompareRun* q = r.Find(t, c, ParamSet::kOracle);
      if (!b || !a || !q) continue;
      os << "  " << c << " after/before " << Ratio(a->indices.path_length_m.rms, b->indices.path_length_m.rms)
         << ", after/oracle " << Ratio(a->indices.path_length_m.rms, q->indices.path_length_m.rms) << ";";
    }
    os << "\n";
    for (const auto& run : r.runs)
      if (run.trajectory == t && run.dac_clamped_samples > 0)
        os << "  note: " << run.controller << " " << ParamSetName(run.params) << " held the DAC at its limit for "
           << run.dac_clamped_samples << " samples\n";
  }
  return os.str();
}

Json CompareJson(const CompareResult& r, const CompareOptions&, const CompareSources& s) {
  Json j = Json::Object();
  j["plant"] = s.plant;
  j["plant_is_model"] = s.plant_is_model;
  j["before"] = s.before;
  j["after"] = s.after;
  Json results = Json::Array();
  for (const auto& run : r.runs) {
    Json e = Json::Object();
    e["trajectory"] = run.trajectory;
    e["controller"] = run.controller;
    e["params"] = ParamSetName(run.params);
    e["indices"] = IndicesJson(run.indices);
    e["dac_clamped_samples"] = run.dac_clamped_samples;
    e["peak_current_A"] = run.peak_current_A;
    results.Push(e);
  }
  j["results"] = results;
  return j;
}

std::vector<std::string> WriteCompareOutputs(const CompareResult& r, const CompareOptions& o,
                                             const CompareSources& s, const std::string& folder) {
  PrepareOutputFolder(folder);
  WriteFileAtomic((fs::path(folder) / "compare.txt").string(), FormatCompareTables(r, o, s));
  WriteFileAtomic((fs::path(folder) / "compare.json").string(), CompareJson(r, o, s).Dump() + "\n");
  // The regenerated feed-forward tables, ready to load into the robot.
  const fs::path ff_dir = fs::path(folder) / "ff_tables";
  fs::create_directories(ff_dir);
  for (const auto& run : r.runs) {
    if (run.ff_table.t_s.empty() || run.params == ParamSet::kOracle || run.controller != "FF") continue;
    const std::string name = run.trajectory + "_FF_" + ParamSetName(run.params) + ".csv";
    const std::string params = run.params == ParamSet::kAfter ? s.after : s.before;
    WriteFileAtomic((ff_dir / name).string(),
                    FormatCsv({{"format", "wmrid-ff-table 1"}, {"trajectory", run.trajectory}, {"params", params}},
                              {"t_s", "dac_left_V", "dac_right_V"},
                              {run.ff_table.t_s, run.ff_table.dac_left_V, run.ff_table.dac_right_V}));
  }
  // Errors against time, before and after overlaid (thesis Figs. 8.2-8.20), and floor paths.
  const fs::path plot_dir = fs::path(folder) / "plots";
  fs::create_directories(plot_dir);
  std::vector<std::string> written;
  const auto& pal = plot::Palette();
  for (const auto& t : o.trajectories) {
    struct Channel {
      const char* file;
      const char* name;
      const char* unit;
      double scale;
      std::vector<double> CompareRun::*signal;
    };
    const Channel channels[] = {{"path", "path length error", "mm", 1e3, &CompareRun::path_error_m},
                                {"heading", "heading error", "mrad", 1e3, &CompareRun::heading_error_rad}};
    for (const auto& ch : channels) {
      plot::Figure fig;
      fig.width = 1100;
      fig.height = 260 * static_cast<int>(o.controllers.size()) + 120;
      fig.title = t + ": " + ch.name + " against time, controllers from before, after and oracle parameters";
      for (const auto& c : o.controllers) {
        plot::Axes ax;
        ax.title = c;
        ax.ylabel = std::string(ch.name) + " (" + ch.unit + ")";
        ax.xlabel = "time (s)";
        ax.zero_line = true;
        int colour = 0;
        for (ParamSet p : kSets) {
          const CompareRun* run = r.Find(t, c, p);
          if (!run) continue;
          plot::Series se;
          se.label = ParamSetName(p);
          se.x = run->t_s;
          for (double v : run->*ch.signal) se.y.push_back(v * ch.scale);
          se.color = pal[colour++ % pal.size()];
          se.style = p == ParamSet::kOracle ? plot::LineStyle::kDashed : plot::LineStyle::kLine;
          se.line_width = p == ParamSet::kOracle ? 1 : 2;
          ax.series.push_back(se);
        }
        fig.panels.push_back(ax);
      }
      const std::string name = t + "_" + ch.file + "_error.png";
      plot::SavePng(fig, (plot_dir / name).string());
      written.push_back("plots/" + name);
    }
    // Floor path (Figs. 6.11-6.12) for trajectories that turn.
    const CompareRun* any = r.Find(t, o.controllers.front(), ParamSet::kBefore);
    double ymax = 0;
    if (any)
      for (double y : any->desired_y_m) ymax = std::max(ymax, std::abs(y));
    if (any && ymax > 1e-6) {
      plot::Figure fig;
      fig.width = 1100;
      fig.height = 600;
      fig.title = t + ": floor path of G (true plant state)";
      plot::Axes ax;
      ax.xlabel = "x (m)";
      ax.ylabel = "y (m)";
      plot::Series d;
      d.label = "desired";
      d.x = any->desired_x_m;
      d.y = any->desired_y_m;
      d.color = cv::Scalar(0, 0, 0);
      d.style = plot::LineStyle::kDashed;
      ax.series.push_back(d);
      int colour = 0;
      for (const auto& c : o.controllers) {
        for (ParamSet p : {ParamSet::kBefore, ParamSet::kAfter}) {
          const CompareRun* run = r.Find(t, c, p);
          if (!run) continue;
          plot::Series se;
          se.label = c + " " + ParamSetName(p);
          se.x = run->floor_x_m;
          se.y = run->floor_y_m;
          se.color = pal[colour++ % pal.size()];
          ax.series.push_back(se);
        }
      }
      fig.panels.push_back(ax);
      const std::string name = t + "_floor_path.png";
      plot::SavePng(fig, (plot_dir / name).string());
      written.push_back("plots/" + name);
    }
  }
  return written;
}

}  // namespace wmrid::app
