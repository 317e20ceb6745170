#include "wmrid/report/compare_figures.hpp"

#include <algorithm>
#include <cmath>

namespace wmrid::report {
namespace {

const ParamSet kSets[] = {ParamSet::kBefore, ParamSet::kAfter, ParamSet::kOracle};

struct Channel {
  const char* file;
  const char* name;
  const char* unit;
  double scale;
  std::vector<double> CompareRun::*signal;
};

plot::Figure ErrorFigure(const CompareResult& r, const CompareOptions& o, const std::string& t, const Channel& ch) {
  const auto& pal = plot::Palette();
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
  return fig;
}

plot::Figure FloorPathFigure(const CompareResult& r, const CompareOptions& o, const std::string& t,
                             const CompareRun& any) {
  const auto& pal = plot::Palette();
  plot::Figure fig;
  fig.width = 1100;
  fig.height = 600;
  fig.title = t + ": floor path of G (true plant state)";
  plot::Axes ax;
  ax.xlabel = "x (m)";
  ax.ylabel = "y (m)";
  plot::Series d;
  d.label = "desired";
  d.x = any.desired_x_m;
  d.y = any.desired_y_m;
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
  return fig;
}

}  // namespace

std::vector<std::pair<std::string, plot::Figure>> CompareFigures(const CompareResult& r, const CompareOptions& o) {
  std::vector<std::pair<std::string, plot::Figure>> out;
  const Channel channels[] = {{"path", "path length error", "mm", 1e3, &CompareRun::path_error_m},
                              {"heading", "heading error", "mrad", 1e3, &CompareRun::heading_error_rad}};
  for (const auto& t : o.trajectories) {
    for (const auto& ch : channels) out.emplace_back(t + "_" + ch.file + "_error.png", ErrorFigure(r, o, t, ch));
    const CompareRun* any = r.Find(t, o.controllers.front(), ParamSet::kBefore);
    double ymax = 0;
    if (any)
      for (double y : any->desired_y_m) ymax = std::max(ymax, std::abs(y));
    if (any && ymax > 1e-6) out.emplace_back(t + "_floor_path.png", FloorPathFigure(r, o, t, *any));
  }
  return out;
}

}  // namespace wmrid::report
