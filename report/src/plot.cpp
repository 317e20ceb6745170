#include "wmrid/report/plot.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "wmrid/report/png.hpp"

namespace wmrid::plot {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
// cv::line and cv::circle take fixed-point coordinates with this many fractional bits: smoother
// anti-aliased curves than rounding to whole pixels.
constexpr int kShift = 4;
constexpr double kSub = 1 << kShift;

// Functions, not namespace-scope cv::Scalar objects: Render may run from another translation
// unit's static initialiser, before such objects would be constructed.
cv::Scalar Black() { return {0, 0, 0}; }
cv::Scalar White() { return {255, 255, 255}; }
cv::Scalar GridColor() { return {232, 232, 232}; }
cv::Scalar ZeroLineColor() { return {120, 120, 120}; }
cv::Scalar FrameColor() { return {150, 150, 150}; }

// ---------------------------------------------------------------------------------------------
// Text

struct Font {
  double scale;
  int thickness;
};

struct Fonts {
  double scale;  // figure size relative to the 1000 x 700 reference
  Font tick, label, title, suptitle, legend;
};

Fonts MakeFonts(int width, int height) {
  const double s = std::clamp(std::min(width / 1000.0, height / 700.0), 0.55, 3.0);
  const int t = s >= 1.6 ? 2 : 1;
  // Thicker Hershey strokes read as bold only when the glyphs are large enough not to smear.
  const int bold = s >= 0.9 ? t + 1 : t;
  return {s, {0.50 * s, t}, {0.58 * s, t}, {0.64 * s, t}, {0.72 * s, bold}, {0.50 * s, t}};
}

// Line width in whole pixels and marker radius in (sub-)pixels, scaled from the reference size.
int ScaledWidth(int w, double scale) {
  return std::max(1, static_cast<int>(std::lround(std::max(1, w) * scale)));
}
double ScaledRadius(double r, double scale) { return std::max(1.0, std::max(1.0, r) * scale); }

// Extent of a line of text: width, height above the baseline, depth below it.
struct TextBox {
  int width = 0, ascent = 0, descent = 0;
  int height() const { return ascent + descent; }
};

TextBox Measure(const std::string& ascii, const Font& f) {
  if (ascii.empty()) return {};
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(ascii, kFont, f.scale, f.thickness, &baseline);
  return {sz.width, sz.height, baseline};
}

// Draws ascii with its top-left corner at (x, y_top).
void PutText(cv::Mat& img, const std::string& ascii, int x, int y_top, const Font& f,
             const cv::Scalar& color = Black()) {
  if (ascii.empty()) return;
  const TextBox b = Measure(ascii, f);
  cv::putText(img, ascii, {x, y_top + b.ascent}, kFont, f.scale, color, f.thickness, cv::LINE_AA);
}

// Draws ascii rotated 90 degrees counter-clockwise (reading bottom to top), centred on
// (cx, cy). Rendered black on white off-screen, then merged with min(): valid on the white
// margin where axis labels live.
void PutTextVertical(cv::Mat& img, const std::string& ascii, int cx, int cy, const Font& f) {
  if (ascii.empty()) return;
  const TextBox b = Measure(ascii, f);
  cv::Mat tile(b.height() + 4, b.width + 4, img.type(), White());
  PutText(tile, ascii, 2, 2, f);
  cv::Mat rotated;
  cv::rotate(tile, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect dst(cx - rotated.cols / 2, cy - rotated.rows / 2, rotated.cols, rotated.rows);
  const cv::Rect clipped = dst & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.empty()) return;
  cv::Mat src = rotated(cv::Rect(clipped.x - dst.x, clipped.y - dst.y, clipped.width,
                                 clipped.height));
  cv::Mat out = img(clipped);
  cv::min(out, src, out);
}

// ---------------------------------------------------------------------------------------------
// Ranges and ticks

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool valid() const { return lo <= hi; }
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void Add(const Range& r) {
    if (!r.valid()) return;
    lo = std::min(lo, r.lo);
    hi = std::max(hi, r.hi);
  }
  double span() const { return hi - lo; }
};

// Finite data range of one coordinate; only points whose x and y are both finite count.
Range DataRange(const Axes& ax, bool want_x) {
  Range r;
  for (const Series& s : ax.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) r.Add(want_x ? s.x[i] : s.y[i]);
    }
  }
  return r;
}

// A drawable range: explicit limits as given (swapped if reversed), data padded by 4 %, a
// single value or an empty set widened so that the mapping never divides by zero.
Range Finish(Range r, const std::optional<std::pair<double, double>>& lim) {
  bool pad = true;
  if (lim && std::isfinite(lim->first) && std::isfinite(lim->second)) {
    r.lo = std::min(lim->first, lim->second);
    r.hi = std::max(lim->first, lim->second);
    pad = false;
  }
  if (!r.valid()) return {0.0, 1.0};
  const double mag = std::max(std::abs(r.lo), std::abs(r.hi));
  // Spans below ~1e-12 of the magnitude cannot be ticked in double precision.
  if (r.span() <= 1e-12 * mag || r.span() == 0.0) {
    const double half = mag > 0.0 ? 0.1 * mag : 1.0;
    const double c = 0.5 * (r.lo + r.hi);
    return {c - half, c + half};
  }
  if (pad) {
    const double p = 0.04 * r.span();
    r.lo -= p;
    r.hi += p;
  }
  return r;
}

std::string FormatTick(double v, double step, bool scientific, int sig_digits, int decimals) {
  if (std::abs(v) < 1e-9 * step) v = 0.0;
  char buf[64];
  if (scientific) {
    std::snprintf(buf, sizeof buf, "%.*g", sig_digits, v);
    // "2e-05" -> "2e-5", "1e+06" -> "1e6"
    std::string s(buf);
    const auto e = s.find('e');
    if (e != std::string::npos) {
      std::string mant = s.substr(0, e);
      std::string exp = s.substr(e + 1);
      const bool neg = !exp.empty() && exp[0] == '-';
      if (!exp.empty() && (exp[0] == '-' || exp[0] == '+')) exp.erase(0, 1);
      exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
      s = mant + "e" + (neg ? "-" : "") + exp;
    }
    return s;
  }
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

// Tick layout for a pixel length: as many ticks as fit with readable spacing.
// along_x: labels sit side by side, so they need their width plus a gap; otherwise their height.
Ticks FitTicks(const Range& r, double length_px, bool along_x, const Font& f) {
  const int cap = 9;
  const TextBox em = Measure("0", f);
  std::optional<Ticks> tight;  // the coarsest layout with two or more ticks that does not overlap
  Ticks coarsest;
  for (int n = cap; n >= 2; --n) {
    Ticks t = NiceTicks(r.lo, r.hi, n);
    const double spacing = t.step / r.span() * length_px;
    int extent = 0;
    for (const auto& l : t.labels) {
      const TextBox b = Measure(l, f);
      extent = std::max(extent, along_x ? b.width : b.height());
    }
    const double comfortable = along_x ? std::max(extent + 3.0 * em.width, 55.0) : 2.4 * extent;
    const double minimal = along_x ? extent + 1.5 * em.width : 1.4 * extent;
    if (t.values.size() >= 2 && spacing >= comfortable) return t;
    if (t.values.size() >= 2 && spacing >= minimal) tight = t;
    coarsest = t;
  }
  // A short axis: two labelled ticks close together beat a single one (or none).
  return tight ? *tight : coarsest;
}

// ---------------------------------------------------------------------------------------------
// Geometry

struct Mapping {
  Range x, y;
  cv::Rect box;  // plot area in image pixels
  double scale = 1.0;  // Fonts::scale, for line widths and marker sizes
  double px(double v) const { return box.x + (v - x.lo) / x.span() * box.width; }
  double py(double v) const { return box.y + box.height - (v - y.lo) / y.span() * box.height; }
};

// Liang-Barsky clip of segment a-b to rect r (in doubles, so far-off points cannot overflow the
// integer coordinates OpenCV draws with).
bool ClipSegment(cv::Point2d& a, cv::Point2d& b, const cv::Rect2d& r) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const std::array<double, 4> p{-dx, dx, -dy, dy};
  const std::array<double, 4> q{a.x - r.x, r.x + r.width - a.x, a.y - r.y, r.y + r.height - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
    } else {
      const double t = q[i] / p[i];
      if (p[i] < 0.0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
      if (t0 > t1) return false;
    }
  }
  const cv::Point2d a0 = a;
  a = a0 + t0 * cv::Point2d(dx, dy);
  b = a0 + t1 * cv::Point2d(dx, dy);
  return true;
}

cv::Point Fixed(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * kSub)), static_cast<int>(std::lround(p.y * kSub))};
}

void Segment(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& c, int width) {
  cv::line(img, Fixed(a), Fixed(b), c, width, cv::LINE_AA, kShift);
}

// Polyline through pixel points; a non-finite point breaks the line. Dashes keep their phase
// across vertices so dense data still reads as dashed.
void Polyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Rect2d& clip,
              const cv::Scalar& c, int width, bool dashed) {
  const double on = 9.0 + 2.0 * width, off = 5.0 + 2.0 * width;
  double phase = 0.0;  // distance into the current on+off period
  for (std::size_t i = 1; i < pts.size(); ++i) {
    cv::Point2d a = pts[i - 1], b = pts[i];
    if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y)) {
      phase = 0.0;
      continue;
    }
    const double full = cv::norm(b - a);
    if (!ClipSegment(a, b, clip)) {
      if (dashed) phase = std::fmod(phase + full, on + off);
      continue;
    }
    if (!dashed) {
      Segment(img, a, b, c, width);
      continue;
    }
    const double len = cv::norm(b - a);
    if (len <= 0.0) continue;
    const cv::Point2d dir = (b - a) * (1.0 / len);
    double s = 0.0;
    while (s < len) {
      const bool drawing = phase < on;
      const double run = std::min(len - s, drawing ? on - phase : on + off - phase);
      if (drawing) Segment(img, a + dir * s, a + dir * (s + run), c, width);
      s += run;
      phase = std::fmod(phase + run, on + off);
    }
  }
}

void DrawMarker(cv::Mat& img, const cv::Point2d& p, Marker m, double rr, const cv::Scalar& c,
                int width) {
  switch (m) {
    case Marker::kCircle:
      cv::circle(img, Fixed(p), static_cast<int>(rr * kSub), c, cv::FILLED, cv::LINE_AA, kShift);
      break;
    case Marker::kSquare: {
      const double h = 0.9 * rr;
      std::vector<cv::Point> q{Fixed(p + cv::Point2d(-h, -h)), Fixed(p + cv::Point2d(h, -h)),
                               Fixed(p + cv::Point2d(h, h)), Fixed(p + cv::Point2d(-h, h))};
      cv::fillConvexPoly(img, q, c, cv::LINE_AA, kShift);
      break;
    }
    case Marker::kTriangle: {
      const double h = 1.2 * rr;
      std::vector<cv::Point> q{Fixed(p + cv::Point2d(0, -h)),
                               Fixed(p + cv::Point2d(0.866 * h, 0.5 * h)),
                               Fixed(p + cv::Point2d(-0.866 * h, 0.5 * h))};
      cv::fillConvexPoly(img, q, c, cv::LINE_AA, kShift);
      break;
    }
    case Marker::kCross: {
      const double h = 1.1 * rr;
      const int w = std::max(1, width);
      Segment(img, p + cv::Point2d(-h, -h), p + cv::Point2d(h, h), c, w);
      Segment(img, p + cv::Point2d(-h, h), p + cv::Point2d(h, -h), c, w);
      break;
    }
  }
}

bool HasLine(LineStyle s) { return s != LineStyle::kMarkers; }
bool HasMarkers(LineStyle s) { return s == LineStyle::kMarkers || s == LineStyle::kLineMarkers; }

cv::Scalar SeriesColor(const Series& s, std::size_t index) {
  return s.color ? *s.color : Palette()[index % Palette().size()];
}

std::vector<cv::Point2d> ToPixels(const Series& s, const Mapping& m) {
  std::vector<cv::Point2d> pts;
  pts.reserve(s.x.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
      pts.emplace_back(m.px(s.x[i]), m.py(s.y[i]));
    } else {
      pts.emplace_back(nan, nan);
    }
  }
  return pts;
}

enum class Layer { kLines, kMarkers, kBoth };

void DrawSeries(cv::Mat& img, const Series& s, std::size_t index, const Mapping& m,
                Layer layer = Layer::kBoth) {
  const cv::Scalar c = SeriesColor(s, index);
  const std::vector<cv::Point2d> pts = ToPixels(s, m);
  const cv::Rect2d box(m.box.x, m.box.y, m.box.width, m.box.height);
  if (HasLine(s.style) && layer != Layer::kMarkers) {
    Polyline(img, pts, box, c, ScaledWidth(s.line_width, m.scale), s.style == LineStyle::kDashed);
  }
  if (HasMarkers(s.style) && layer != Layer::kLines) {
    for (const auto& p : pts) {
      if (std::isfinite(p.x) && box.contains(p)) {
        DrawMarker(img, p, s.marker, ScaledRadius(s.marker_size, m.scale), c,
                   ScaledWidth(s.line_width, m.scale));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Legend and notes

struct Block {
  cv::Size size;
  std::vector<std::string> lines;  // ascii
  std::vector<const Series*> series;
  std::vector<std::size_t> index;  // palette index of each legend series
};

// Legend line sample length: tied to the text size so it scales with the figure.
int SampleLength(const Font& f) { return static_cast<int>(2.2 * Measure("Ag", f).height()); }

Block LegendBlock(const Axes& ax, const Font& f) {
  Block b;
  if (!ax.legend) return b;
  int w = 0;
  for (std::size_t i = 0; i < ax.series.size(); ++i) {
    if (ax.series[i].label.empty()) continue;
    b.lines.push_back(ToAscii(ax.series[i].label));
    b.series.push_back(&ax.series[i]);
    b.index.push_back(i);
    w = std::max(w, Measure(b.lines.back(), f).width);
  }
  if (b.lines.empty()) return b;
  const TextBox em = Measure("Ag", f);
  const int row = static_cast<int>(em.height() * 1.55);
  b.size = {12 + SampleLength(f) + 10 + w + 12, static_cast<int>(b.lines.size()) * row + 12};
  return b;
}

Block NotesBlock(const Axes& ax, const Font& f) {
  Block b;
  int w = 0;
  for (const auto& n : ax.notes) {
    b.lines.push_back(ToAscii(n));
    w = std::max(w, Measure(b.lines.back(), f).width);
  }
  if (b.lines.empty()) return b;
  const TextBox em = Measure("Ag", f);
  const int row = static_cast<int>(em.height() * 1.55);
  b.size = {w + 24, static_cast<int>(b.lines.size()) * row + 12};
  return b;
}

int RowHeight(const Font& f) { return static_cast<int>(Measure("Ag", f).height() * 1.55); }

void DrawFrame(cv::Mat& img, const cv::Rect& r) {
  cv::rectangle(img, r, White(), cv::FILLED);
  cv::rectangle(img, r, FrameColor(), 1, cv::LINE_8);
}

void DrawLegend(cv::Mat& img, const Block& b, const cv::Rect& r, const Font& f, double scale) {
  DrawFrame(img, r);
  const int row = RowHeight(f);
  const TextBox em = Measure("Ag", f);
  for (std::size_t i = 0; i < b.lines.size(); ++i) {
    const Series& s = *b.series[i];
    const cv::Scalar c = SeriesColor(s, b.index[i]);
    const int top = r.y + 6 + static_cast<int>(i) * row;
    const double cy = top + row / 2.0;
    const cv::Point2d a(r.x + 12, cy), e(r.x + 12 + SampleLength(f), cy);
    const cv::Rect2d clip(0, 0, img.cols, img.rows);
    if (HasLine(s.style)) {
      Polyline(img, {a, e}, clip, c, ScaledWidth(s.line_width, scale),
               s.style == LineStyle::kDashed);
    }
    if (HasMarkers(s.style)) {
      DrawMarker(img, (a + e) * 0.5, s.marker, ScaledRadius(s.marker_size, scale), c,
                 ScaledWidth(s.line_width, scale));
    }
    PutText(img, b.lines[i], r.x + 12 + SampleLength(f) + 10,
            static_cast<int>(cy - em.height() / 2.0), f);
  }
}

void DrawNotes(cv::Mat& img, const Block& b, const cv::Rect& r, const Font& f) {
  DrawFrame(img, r);
  const int row = RowHeight(f);
  const TextBox em = Measure("Ag", f);
  for (std::size_t i = 0; i < b.lines.size(); ++i) {
    const int top = r.y + 6 + static_cast<int>(i) * row;
    PutText(img, b.lines[i], r.x + 12, top + (row - em.height()) / 2, f);
  }
}

// The four inner corners of box for a block of size sz, in order of preference.
std::array<cv::Rect, 4> Corners(const cv::Rect& box, cv::Size sz) {
  const int m = 8;
  const int l = box.x + m, r = box.x + box.width - m - sz.width;
  const int t = box.y + m, btm = box.y + box.height - m - sz.height;
  return {cv::Rect(r, t, sz.width, sz.height), cv::Rect(l, t, sz.width, sz.height),
          cv::Rect(r, btm, sz.width, sz.height), cv::Rect(l, btm, sz.width, sz.height)};
}

// Pixels of drawn data under r, from a mask of everything the series cover.
double Covered(const cv::Mat& mask, const cv::Rect& r) {
  const cv::Rect c = r & cv::Rect(0, 0, mask.cols, mask.rows);
  if (c.empty()) return 0.0;
  return cv::countNonZero(mask(c));
}

// Chooses corners for the legend and the notes that hide the least data and do not overlap.
void PlaceBlocks(const Axes& ax, const Mapping& m, const Block& legend, const Block& notes,
                 cv::Rect* legend_rect, cv::Rect* notes_rect) {
  cv::Mat mask(m.box.y + m.box.height + 1, m.box.x + m.box.width + 1, CV_8U, cv::Scalar(0));
  for (std::size_t i = 0; i < ax.series.size(); ++i) {
    Series s = ax.series[i];
    s.color = cv::Scalar(255);
    s.line_width = std::max(1, s.line_width) + 6;
    s.marker_size = std::max(1.0, s.marker_size) + 4.0;
    if (s.style == LineStyle::kDashed) s.style = LineStyle::kLine;
    DrawSeries(mask, s, i, m);
  }
  const bool want_l = !legend.lines.empty(), want_n = !notes.lines.empty();
  const auto lc = Corners(m.box, legend.size);
  const auto nc = Corners(m.box, notes.size);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < (want_l ? 4 : 1); ++i) {
    for (int j = 0; j < (want_n ? 4 : 1); ++j) {
      double cost = 0.0;
      if (want_l) cost += Covered(mask, lc[i]);
      if (want_n) cost += Covered(mask, nc[j]);
      if (want_l && want_n && (lc[i] & nc[j]).area() > 0) cost += 1e9;
      cost += 0.01 * (i + j);  // ties: preference order of Corners()
      if (cost < best) {
        best = cost;
        if (want_l) *legend_rect = lc[i];
        if (want_n) *notes_rect = nc[j];
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Layout

struct PanelLayout {
  Range x, y;
  Ticks xt, yt;
  bool show_x = true;  // x tick labels and x label
  int top = 0, bottom = 0;
  cv::Rect box;
};

void Validate(const Figure& f) {
  if (f.width < 200 || f.height < 150) {
    throw std::invalid_argument("plot::Render: figure must be at least 200 x 150 pixels, got " +
                                std::to_string(f.width) + " x " + std::to_string(f.height));
  }
  if (!f.height_ratios.empty()) {
    if (f.height_ratios.size() != f.panels.size()) {
      throw std::invalid_argument("plot::Render: " + std::to_string(f.height_ratios.size()) +
                                  " height_ratios for " + std::to_string(f.panels.size()) +
                                  " panels");
    }
    for (double r : f.height_ratios) {
      if (!(r > 0.0) || !std::isfinite(r)) {
        throw std::invalid_argument("plot::Render: height_ratios must be positive and finite");
      }
    }
  }
  for (const Axes& ax : f.panels) {
    for (const Series& s : ax.series) {
      if (s.x.size() != s.y.size()) {
        throw std::invalid_argument("plot::Render: series '" + s.label + "' has " +
                                    std::to_string(s.x.size()) + " x values but " +
                                    std::to_string(s.y.size()) + " y values");
      }
    }
  }
}

// Widens one of the ranges so a data unit spans the same pixels on both axes.
void EqualAspect(Range& x, Range& y, const cv::Rect& box) {
  const double ux = x.span() / box.width, uy = y.span() / box.height;
  if (ux > uy) {
    const double c = 0.5 * (y.lo + y.hi), h = 0.5 * ux * box.height;
    y = {c - h, c + h};
  } else {
    const double c = 0.5 * (x.lo + x.hi), h = 0.5 * uy * box.width;
    x = {c - h, c + h};
  }
}

int MaxLabelWidth(const Ticks& t, const Font& f) {
  int w = 0;
  for (const auto& l : t.labels) w = std::max(w, Measure(l, f).width);
  return w;
}

}  // namespace

// -----------------------------------------------------------------------------------------------

Ticks NiceTicks(double lo, double hi, int max_ticks) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    throw std::invalid_argument("plot::NiceTicks: need finite lo < hi");
  }
  max_ticks = std::max(2, max_ticks);
  const double span = hi - lo;
  int k = static_cast<int>(std::floor(std::log10(span / max_ticks))) - 1;
  static constexpr std::array<double, 3> kMant{1.0, 2.0, 5.0};
  Ticks t;
  long long first = 0, last = -1;
  int mant_index = 0;
  for (int iter = 0; iter < 12; ++iter) {
    for (mant_index = 0; mant_index < 3; ++mant_index) {
      const double step = kMant[mant_index] * std::pow(10.0, k);
      // A relative tolerance keeps ticks that sit on the limits up to rounding.
      first = static_cast<long long>(std::ceil(lo / step - 1e-9));
      last = static_cast<long long>(std::floor(hi / step + 1e-9));
      if (last - first + 1 <= max_ticks) {
        t.step = step;
        break;
      }
    }
    if (t.step > 0.0) break;
    ++k;
  }
  for (long long i = first; i <= last; ++i) {
    // Built as mantissa * 10^k (exact small integers times one power) to avoid accumulated drift.
    double v = static_cast<double>(i) * kMant[mant_index];
    v = k >= 0 ? v * std::pow(10.0, k) : v / std::pow(10.0, -k);
    t.values.push_back(v);
  }

  const double mag = std::max(std::abs(lo), std::abs(hi));
  const bool scientific = mag >= 1e6 || t.step < 1e-4;
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(t.step) + 1e-9)));
  const int sig = std::clamp(static_cast<int>(std::floor(std::log10(std::max(mag, t.step)))) -
                                 static_cast<int>(std::floor(std::log10(t.step) + 1e-9)) + 1,
                             1, 15);
  for (double v : t.values) t.labels.push_back(FormatTick(v, t.step, scientific, sig, decimals));
  return t;
}

std::string ToAscii(const std::string& utf8) {
  struct Entry {
    char32_t cp;
    const char* ascii;
  };
  static constexpr Entry kMap[] = {
      {U'α', "alpha"},   {U'β', "beta"},    {U'γ', "gamma"},  {U'δ', "delta"},   {U'ε', "epsilon"},
      {U'ζ', "zeta"},    {U'η', "eta"},     {U'θ', "theta"},  {U'κ', "kappa"},   {U'λ', "lambda"},
      {U'ν', "nu"},      {U'ξ', "xi"},      {U'π', "pi"},     {U'ρ', "rho"},     {U'σ', "sigma"},
      {U'τ', "tau"},     {U'φ', "phi"},     {U'ϕ', "phi"},    {U'χ', "chi"},     {U'ψ', "psi"},
      {U'ω', "omega"},   {U'Γ', "Gamma"},   {U'Δ', "Delta"},  {U'Θ', "Theta"},   {U'Λ', "Lambda"},
      {U'Π', "Pi"},      {U'Σ', "Sigma"},   {U'Φ', "Phi"},    {U'Ψ', "Psi"},     {U'Ω', "Omega"},
      {U'±', "+/-"},     {U'°', "deg"},     {U'·', "*"},      {U'×', "x"},       {U'÷', "/"},
      {U'−', "-"},       {U'–', "-"},       {U'—', "--"},     {U'≈', "~"},       {U'≤', "<="},
      {U'≥', ">="},      {U'≠', "!="},      {U'→', "->"},     {U'←', "<-"},      {U'∞', "inf"},
      {U'√', "sqrt"},    {U'∑', "Sum"},     {U'∂', "d"},      {U'‖', "||"},      {U'…', "..."},
      {U'‘', "'"},       {U'’', "'"},       {U'“', "\""},     {U'”', "\""},      {U'\u00A0', " "},
      {U'\u2009', " "},  {U'\u202F', " "},  {U'Å', "A"},      {U'é', "e"},       {U'ü', "u"},
      {U'ö', "o"},       {U'ä', "a"},
  };
  // Decode UTF-8; invalid bytes become U+FFFD (drawn as '?').
  std::vector<char32_t> cps;
  for (std::size_t i = 0; i < utf8.size();) {
    const auto c = static_cast<unsigned char>(utf8[i]);
    int n = 0;
    char32_t cp = 0;
    if (c < 0x80) {
      cp = c;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3, cp = c & 0x07;
    } else {
      cps.push_back(0xFFFD);
      ++i;
      continue;
    }
    bool ok = i + n < utf8.size();
    for (int k = 1; ok && k <= n; ++k) {
      const auto cc = static_cast<unsigned char>(utf8[i + k]);
      if ((cc & 0xC0) != 0x80) ok = false;
      else cp = (cp << 6) | (cc & 0x3F);
    }
    if (!ok) {
      cps.push_back(0xFFFD);
      ++i;
      continue;
    }
    cps.push_back(cp);
    i += n + 1;
  }

  auto superscript = [](char32_t cp) -> const char* {
    switch (cp) {
      case U'⁰': return "0";
      case U'¹': return "1";
      case U'²': return "2";
      case U'³': return "3";
      case U'⁴': return "4";
      case U'⁵': return "5";
      case U'⁶': return "6";
      case U'⁷': return "7";
      case U'⁸': return "8";
      case U'⁹': return "9";
      case U'⁻': return "-";
      case U'⁺': return "+";
      default: return nullptr;
    }
  };
  auto subscript = [](char32_t cp) -> const char* {
    if (cp >= U'₀' && cp <= U'₉') {
      static const char* kDigits[] = {"0", "1", "2", "3", "4", "5", "6", "7", "8", "9"};
      return kDigits[cp - U'₀'];
    }
    return nullptr;
  };

  std::string out;
  for (std::size_t i = 0; i < cps.size(); ++i) {
    const char32_t cp = cps[i];
    if (cp < 0x80) {
      out += static_cast<char>(cp);
      continue;
    }
    if (const char* s = superscript(cp)) {
      if (i == 0 || !superscript(cps[i - 1])) out += '^';
      out += s;
      continue;
    }
    if (const char* s = subscript(cp)) {
      if (i == 0 || !subscript(cps[i - 1])) out += '_';
      out += s;
      continue;
    }
    if (cp == U'µ' || cp == U'μ') {
      const bool unit_prefix = i + 1 < cps.size() && cps[i + 1] < 0x80 &&
                               std::isalpha(static_cast<int>(cps[i + 1]));
      out += unit_prefix ? "u" : "mu";
      continue;
    }
    if (cp == 0x0307) {  // combining dot above: time derivative
      out += "_dot";
      continue;
    }
    if (cp == 0x0308) {
      out += "_ddot";
      continue;
    }
    if (cp >= 0x0300 && cp <= 0x036F) continue;  // other combining marks
    const char* mapped = nullptr;
    for (const Entry& e : kMap) {
      if (e.cp == cp) {
        mapped = e.ascii;
        break;
      }
    }
    out += mapped ? mapped : "?";
  }
  return out;
}

const std::vector<cv::Scalar>& Palette() {
  // Okabe & Ito (2008), "Color Universal Design"; RGB values converted to BGR.
  static const std::vector<cv::Scalar> kPalette{
      cv::Scalar(178, 114, 0),    // blue          #0072B2
      cv::Scalar(0, 94, 213),     // vermillion    #D55E00
      cv::Scalar(115, 158, 0),    // bluish green  #009E73
      cv::Scalar(0, 159, 230),    // orange        #E69F00
      cv::Scalar(167, 121, 204),  // reddish purple #CC79A7
      cv::Scalar(233, 180, 86),   // sky blue      #56B4E9
      cv::Scalar(0, 0, 0),        // black
      cv::Scalar(66, 228, 240),   // yellow        #F0E442
  };
  return kPalette;
}

cv::Mat Render(const Figure& fig) {
  Validate(fig);
  cv::Mat img(fig.height, fig.width, CV_8UC3, White());
  const std::size_t n = fig.panels.size();
  const Fonts fonts = MakeFonts(fig.width, fig.height);
  const int pad = std::max(8, fig.width / 100);
  const int tick_len = std::max(4, fig.width / 200);

  const std::string suptitle = ToAscii(fig.title);
  const TextBox sup = Measure(suptitle, fonts.suptitle);
  if (!suptitle.empty()) {
    PutText(img, suptitle, (fig.width - sup.width) / 2, pad, fonts.suptitle);
  }
  if (n == 0) return img;

  // Ranges. Shared x: the union of the panels' data, or the first explicit xlim.
  Range shared_x;
  std::optional<std::pair<double, double>> shared_xlim;
  for (const Axes& ax : fig.panels) {
    shared_x.Add(DataRange(ax, true));
    if (!shared_xlim && ax.xlim) shared_xlim = ax.xlim;
  }
  std::vector<PanelLayout> lay(n);
  std::vector<Range> base_x(n), base_y(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Axes& ax = fig.panels[i];
    const bool own_x = !fig.share_x || ax.equal_aspect;
    base_x[i] = own_x ? Finish(DataRange(ax, true), ax.xlim) : Finish(shared_x, shared_xlim);
    base_y[i] = Finish(DataRange(ax, false), ax.ylim);
    lay[i].show_x = !fig.share_x || i + 1 == n || ax.equal_aspect ||
                    (i + 1 < n && fig.panels[i + 1].equal_aspect);
  }

  const TextBox tick_h = Measure("0.123456789-", fonts.tick);
  const TextBox label_h = Measure("Ag", fonts.label);
  const TextBox title_h = Measure("Ag", fonts.title);
  const int top0 = pad + (suptitle.empty() ? 0 : sup.height() + pad);
  for (std::size_t i = 0; i < n; ++i) {
    const Axes& ax = fig.panels[i];
    lay[i].top = ax.title.empty() ? tick_h.height() / 2 + pad : title_h.height() + pad + 4;
    lay[i].bottom = lay[i].show_x ? tick_len + 6 + tick_h.height() +
                                        (ax.xlabel.empty() ? pad : pad + label_h.height() + pad)
                                  : pad + tick_h.height() / 2;
  }
  double ratio_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) ratio_sum += fig.height_ratios.empty() ? 1.0 : fig.height_ratios[i];

  // Two passes: tick labels set the margins, the margins set the boxes, the boxes set how many
  // ticks fit.
  int left = fig.width / 8;
  const int right = pad + std::max(tick_h.width / 3, 2 * pad);
  for (int pass = 0; pass < 2; ++pass) {
    int deco = top0;
    for (const auto& l : lay) deco += l.top + l.bottom;
    const int avail = std::max(n == 0 ? 0 : static_cast<int>(n) * 20, fig.height - deco - pad);
    int y = top0;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = fig.height_ratios.empty() ? 1.0 : fig.height_ratios[i];
      const int h = std::max(20, static_cast<int>(std::lround(avail * r / ratio_sum)));
      y += lay[i].top;
      lay[i].box = cv::Rect(left, y, std::max(20, fig.width - left - right), h);
      y += h + lay[i].bottom;
    }
    int ytick_w = 0;
    bool any_ylabel = false;
    for (std::size_t i = 0; i < n; ++i) {
      lay[i].x = base_x[i];
      lay[i].y = base_y[i];
      if (fig.panels[i].equal_aspect) EqualAspect(lay[i].x, lay[i].y, lay[i].box);
      lay[i].xt = FitTicks(lay[i].x, lay[i].box.width, true, fonts.tick);
      lay[i].yt = FitTicks(lay[i].y, lay[i].box.height, false, fonts.tick);
      ytick_w = std::max(ytick_w, MaxLabelWidth(lay[i].yt, fonts.tick));
      any_ylabel = any_ylabel || !fig.panels[i].ylabel.empty();
    }
    left = pad + (any_ylabel ? label_h.height() + pad : 0) + ytick_w + 6 + tick_len;
  }

  for (std::size_t i = 0; i < n; ++i) {
    const Axes& ax = fig.panels[i];
    PanelLayout& L = lay[i];
    const Mapping m{L.x, L.y, L.box, fonts.scale};
    const cv::Rect& box = L.box;

    if (ax.grid) {
      for (double v : L.xt.values) {
        const double px = m.px(v);
        Segment(img, {px, double(box.y)}, {px, double(box.y + box.height)}, GridColor(), 1);
      }
      for (double v : L.yt.values) {
        const double py = m.py(v);
        Segment(img, {double(box.x), py}, {double(box.x + box.width), py}, GridColor(), 1);
      }
    }
    if (ax.zero_line && L.y.lo < 0.0 && L.y.hi > 0.0) {
      const double py = m.py(0.0);
      Segment(img, {double(box.x), py}, {double(box.x + box.width), py}, ZeroLineColor(), 1);
    }
    // Markers above every line: measured points must stay visible under a fitted curve.
    for (std::size_t s = 0; s < ax.series.size(); ++s) {
      DrawSeries(img, ax.series[s], s, m, Layer::kLines);
    }
    for (std::size_t s = 0; s < ax.series.size(); ++s) {
      DrawSeries(img, ax.series[s], s, m, Layer::kMarkers);
    }

    cv::rectangle(img, box, Black(), 1, cv::LINE_8);

    // Ticks and their labels (outside the box).
    for (std::size_t k = 0; k < L.xt.values.size(); ++k) {
      const double px = m.px(L.xt.values[k]);
      const double yb = box.y + box.height;
      Segment(img, {px, yb}, {px, yb + tick_len}, Black(), 1);
      if (L.show_x) {
        const TextBox b = Measure(L.xt.labels[k], fonts.tick);
        const int x = std::clamp(static_cast<int>(std::lround(px - b.width / 2.0)), 0,
                                 fig.width - b.width - 1);
        PutText(img, L.xt.labels[k], x, box.y + box.height + tick_len + 6, fonts.tick);
      }
    }
    for (std::size_t k = 0; k < L.yt.values.size(); ++k) {
      const double py = m.py(L.yt.values[k]);
      Segment(img, {double(box.x) - tick_len, py}, {double(box.x), py}, Black(), 1);
      const TextBox b = Measure(L.yt.labels[k], fonts.tick);
      PutText(img, L.yt.labels[k], box.x - tick_len - 6 - b.width,
              static_cast<int>(std::lround(py - b.ascent / 2.0)), fonts.tick);
    }

    const std::string title = ToAscii(ax.title);
    if (!title.empty()) {
      const TextBox b = Measure(title, fonts.title);
      PutText(img, title, box.x + (box.width - b.width) / 2, box.y - pad - b.height(),
              fonts.title);
    }
    const std::string xlabel = ToAscii(ax.xlabel);
    if (L.show_x && !xlabel.empty()) {
      const TextBox b = Measure(xlabel, fonts.label);
      PutText(img, xlabel, box.x + (box.width - b.width) / 2,
              box.y + box.height + tick_len + 6 + tick_h.height() + pad, fonts.label);
    }
    const std::string ylabel = ToAscii(ax.ylabel);
    if (!ylabel.empty()) {
      PutTextVertical(img, ylabel, pad + label_h.height() / 2 + 2, box.y + box.height / 2,
                      fonts.label);
    }

    const Block legend = LegendBlock(ax, fonts.legend);
    const Block notes = NotesBlock(ax, fonts.legend);
    if (!legend.lines.empty() || !notes.lines.empty()) {
      cv::Rect lr, nr;
      PlaceBlocks(ax, m, legend, notes, &lr, &nr);
      if (!legend.lines.empty()) DrawLegend(img, legend, lr, fonts.legend, fonts.scale);
      if (!notes.lines.empty()) DrawNotes(img, notes, nr, fonts.legend);
    }
  }
  return img;
}

void SavePng(const Figure& figure, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) throw std::runtime_error("plot::SavePng: empty path");
  const cv::Mat img = Render(figure);
  const std::vector<std::uint8_t> png = EncodePng(img);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error("plot::SavePng: cannot open '" + tmp + "' for writing: " +
                               std::strerror(errno));
    }
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("plot::SavePng: writing '" + tmp + "' failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error("plot::SavePng: cannot rename '" + tmp + "' to '" + path +
                             "': " + ec.message());
  }
}

}  // namespace wmrid::plot
