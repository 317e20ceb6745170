// Publication-style line plots drawn with OpenCV (cv::line, cv::putText) and written as PNG.
//
// A Figure is one or more Axes (panels) stacked vertically, e.g. a calibration fit over its
// residuals with height_ratios {3, 1}. Each Axes holds Series (x, y as plain vectors: this layer
// knows nothing of the models or of Ceres), labels with units, and optional note lines.
//
// Conventions: white background, axes box, light grid at "nice" ticks (1, 2, 5 x 10^k), a legend
// in the emptiest corner, NaN/inf points skipped (they break a line), degenerate ranges widened.
// OpenCV's Hershey fonts are ASCII only, so every string passes through ToAscii first
// ("sigma", "+/-", "^2", "theta", ...).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace wmrid::plot {

enum class LineStyle { kLine, kMarkers, kLineMarkers, kDashed };
enum class Marker { kCircle, kSquare, kTriangle, kCross };

struct Series {
  std::string label;                // empty: not shown in the legend
  std::vector<double> x, y;         // same length; non-finite points are skipped
  std::optional<cv::Scalar> color;  // BGR; unset: Palette()[index of the series in its Axes]
  LineStyle style = LineStyle::kLine;
  Marker marker = Marker::kCircle;
  // Pixels at the reference size 1000 x 700; scaled with the figure, like the text.
  int line_width = 2;
  double marker_size = 4.0;  // marker radius
};

struct Axes {
  std::string title, xlabel, ylabel;  // labels carry units, e.g. "time (s)"
  std::vector<Series> series;
  std::vector<std::string> notes;     // lines drawn in a box, e.g. "I = 1.2675 V - 0.0094"
  std::optional<std::pair<double, double>> xlim, ylim;  // unset: data range plus 4 % padding
  bool equal_aspect = false;  // one data unit is the same length on x and y (floor paths)
  bool legend = true;
  bool zero_line = false;     // thin line at y = 0
  bool grid = true;
};

struct Figure {
  int width = 1000, height = 700;  // pixels, at least 200 x 150
  std::string title;               // drawn above all panels
  std::vector<Axes> panels;        // top to bottom
  std::vector<double> height_ratios;  // empty: equal; else one positive value per panel
  // Panels share one x range; only the bottom panel draws x tick labels and the x label.
  // A panel with equal_aspect keeps its own x range.
  bool share_x = true;
};

// Tick positions for [lo, hi] with a step of 1, 2 or 5 x 10^k: the finest such step that gives at
// most max_ticks ticks inside the range. labels share one format ("0.0", "0.5", "1.0"; "2e-05"
// for tiny or huge values) and never read like 0.30000000000000004 or "-0".
struct Ticks {
  std::vector<double> values;
  std::vector<std::string> labels;
  double step = 0.0;
};
// Throws std::invalid_argument unless lo, hi are finite and lo < hi. max_ticks < 2 counts as 2.
Ticks NiceTicks(double lo, double hi, int max_ticks = 7);

// UTF-8 to ASCII for the Hershey fonts: Greek letters by name ("theta", "omega", "psi", "zeta",
// "sigma", ...), "±" -> "+/-", superscripts "²", "⁻¹" -> "^2", "^-1", subscripts "₀" -> "_0",
// "°" -> "deg", "µ" -> "u" before a unit letter ("µs") and "mu" otherwise, "·" -> "*",
// "×" -> "x", "−" -> "-", a combining dot above ("θ̇") -> "_dot". Anything else non-ASCII -> "?".
std::string ToAscii(const std::string& utf8);

// The figure as an 8-bit BGR image of exactly width x height pixels.
// Throws std::invalid_argument for a too-small size, bad height_ratios, or a series whose x and
// y lengths differ.
cv::Mat Render(const Figure& figure);

// Renders and writes a PNG: to path + ".tmp" first, then renamed onto path, so a reader never
// sees half a file. Throws std::runtime_error naming the path on failure, leaving no file behind.
void SavePng(const Figure& figure, const std::string& path);

// Okabe-Ito colour-blind-safe palette in BGR, ordered for plotting on white (yellow last).
const std::vector<cv::Scalar>& Palette();

}  // namespace wmrid::plot
