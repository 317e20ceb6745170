#include "wmrid/report/plot.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace wmrid::plot {
namespace {

namespace fs = std::filesystem;

// Steps of the form {1, 2, 5} x 10^k.
bool IsNiceStep(double step) {
  const double k = std::floor(std::log10(step) + 1e-9);
  const double m = step / std::pow(10.0, k);
  return std::abs(m - 1.0) < 1e-9 || std::abs(m - 2.0) < 1e-9 || std::abs(m - 5.0) < 1e-9;
}

void ExpectNice(double lo, double hi, int max_ticks) {
  SCOPED_TRACE("[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  const Ticks t = NiceTicks(lo, hi, max_ticks);
  ASSERT_GE(t.values.size(), 2u);
  EXPECT_LE(t.values.size(), static_cast<std::size_t>(max_ticks));
  EXPECT_TRUE(IsNiceStep(t.step)) << t.step;
  ASSERT_EQ(t.labels.size(), t.values.size());
  const double tol = 1e-9 * (hi - lo);
  for (std::size_t i = 0; i < t.values.size(); ++i) {
    EXPECT_GE(t.values[i], lo - tol);
    EXPECT_LE(t.values[i], hi + tol);
    if (i > 0) {
      EXPECT_NEAR(t.values[i] - t.values[i - 1], t.step, 1e-9 * t.step);
    }
    const std::string& l = t.labels[i];
    EXPECT_LE(l.size(), 10u) << l;  // no 0.30000000000000004
    EXPECT_NE(l, "-0");
    EXPECT_NEAR(std::stod(l), t.values[i], 1e-6 * t.step) << l;
  }
}

TEST(NiceTicks, UnitRange) {
  const Ticks t = NiceTicks(0.0, 1.0, 6);
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"}));
}

TEST(NiceTicks, NoFloatingPointNoise) {
  const Ticks t = NiceTicks(0.0, 1.0, 11);
  EXPECT_DOUBLE_EQ(t.step, 0.1);
  ASSERT_EQ(t.labels.size(), 11u);
  EXPECT_EQ(t.labels[3], "0.3");
  EXPECT_EQ(t.values[3], 0.3);  // built as 3 / 10, not 0.1 + 0.1 + 0.1
}

TEST(NiceTicks, SymmetricAroundZeroHasPlainZero) {
  const Ticks t = NiceTicks(-0.37, 0.41, 7);
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"-0.2", "0.0", "0.2", "0.4"}));
}

TEST(NiceTicks, IntegerSteps) {
  const Ticks t = NiceTicks(0.0, 30.0, 7);
  EXPECT_DOUBLE_EQ(t.step, 5.0);
  EXPECT_EQ(t.labels.front(), "0");
  EXPECT_EQ(t.labels.back(), "30");
}

TEST(NiceTicks, SeveralRanges) {
  ExpectNice(0.0, 1.0, 7);
  ExpectNice(-10.0, 10.0, 7);
  ExpectNice(0.012, 0.0187, 6);
  ExpectNice(-3.3e-3, 2.1e-3, 7);
  ExpectNice(97.0, 103.0, 5);
  ExpectNice(1234.0, 98765.0, 8);
  ExpectNice(-1.5, -1.2, 4);
  ExpectNice(0.0, 62.5, 9);
  ExpectNice(0.0, 1e-7, 5);
  ExpectNice(3e6, 4.2e6, 6);
  ExpectNice(1.0, 1.0 + 1e-6, 5);
}

TEST(NiceTicks, ScientificLabelsAreCompact) {
  const Ticks t = NiceTicks(0.0, 5e-5, 6);
  EXPECT_EQ(t.labels[1], "1e-5");
  const Ticks big = NiceTicks(0.0, 5e6, 6);
  EXPECT_EQ(big.labels[1], "1e6");
}

TEST(NiceTicks, RejectsBadRanges) {
  EXPECT_THROW(NiceTicks(1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(NiceTicks(2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(NiceTicks(0.0, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(NiceTicks(std::nan(""), 1.0), std::invalid_argument);
}

TEST(ToAscii, CommonSymbols) {
  EXPECT_EQ(ToAscii("I = 1.27 V ± 0.01 (σ)"), "I = 1.27 V +/- 0.01 (sigma)");
  EXPECT_EQ(ToAscii("θ ω ψ ζ"), "theta omega psi zeta");
  EXPECT_EQ(ToAscii("kg·m²"), "kg*m^2");
  EXPECT_EQ(ToAscii("m s⁻²"), "m s^-2");
  EXPECT_EQ(ToAscii("I₀"), "I_0");
  EXPECT_EQ(ToAscii("45°"), "45deg");
  EXPECT_EQ(ToAscii("t (µs)"), "t (us)");
  EXPECT_EQ(ToAscii("µ"), "mu");
  EXPECT_EQ(ToAscii("θ̇"), "theta_dot");
  EXPECT_EQ(ToAscii("a − b"), "a - b");
  EXPECT_EQ(ToAscii("plain ascii"), "plain ascii");
}

TEST(ToAscii, InvalidUtf8BecomesQuestionMark) {
  EXPECT_EQ(ToAscii(std::string("a\xff" "b")), "a?b");
  EXPECT_EQ(ToAscii(std::string("a\xce")), "a?");  // truncated sequence
  EXPECT_EQ(ToAscii("\u4e2d"), "?");
}

TEST(Palette, DistinctColours) {
  const auto& p = Palette();
  ASSERT_GE(p.size(), 7u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) EXPECT_NE(p[i], p[j]);
  }
}

Series Line(std::vector<double> x, std::vector<double> y, std::string label = "data") {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

// Non-white pixels strictly inside the rectangle spanned by the image's interior (the axes box
// sits there; margins are excluded by a generous inset).
int InkInside(const cv::Mat& img, double inset) {
  const int dx = static_cast<int>(img.cols * inset), dy = static_cast<int>(img.rows * inset);
  cv::Mat roi = img(cv::Rect(dx, dy, img.cols - 2 * dx, img.rows - 2 * dy));
  cv::Mat gray;
  cv::cvtColor(roi, gray, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(gray < 200);
}

TEST(Render, SizeAndInk) {
  Figure f;
  f.width = 800;
  f.height = 500;
  Axes ax;
  ax.title = "sine";
  ax.xlabel = "time (s)";
  ax.ylabel = "ω (rad/s)";
  std::vector<double> x, y;
  for (int i = 0; i <= 200; ++i) {
    x.push_back(i * 0.05);
    y.push_back(std::sin(i * 0.05));
  }
  ax.series.push_back(Line(x, y, "sin"));
  f.panels.push_back(ax);
  const cv::Mat img = Render(f);
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 500);
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_GT(InkInside(img, 0.25), 200);
  // Background is white: the top-right corner pixel stays untouched.
  EXPECT_EQ(img.at<cv::Vec3b>(0, img.cols - 1), cv::Vec3b(255, 255, 255));
}

TEST(Render, DataColourAppearsInsideAxes) {
  Figure f;
  Axes ax;
  Series s = Line({0.0, 1.0}, {0.0, 1.0});
  s.color = cv::Scalar(0, 0, 255);
  s.line_width = 3;
  ax.series.push_back(s);
  ax.legend = false;
  f.panels.push_back(ax);
  const cv::Mat img = Render(f);
  // The diagonal crosses the image centre.
  const cv::Mat centre = img(cv::Rect(img.cols / 2 - 40, img.rows / 2 - 40, 80, 80));
  cv::Mat red;
  cv::inRange(centre, cv::Scalar(0, 0, 200), cv::Scalar(60, 60, 255), red);
  EXPECT_GT(cv::countNonZero(red), 20);
}

TEST(Render, DegenerateInputsDoNotCrash) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Axes> cases(8);
  cases[0].series.push_back(Line({}, {}));                                   // empty series
  cases[1].series.push_back(Line({1.0}, {2.0}));                             // single point
  cases[2].series.push_back(Line({0.0, 1.0, 2.0}, {3.0, 3.0, 3.0}));         // constant y
  cases[3].series.push_back(Line({5.0, 5.0}, {0.0, 1.0}));                   // constant x
  cases[4].series.push_back(Line({nan, inf, 1.0}, {0.0, nan, -inf}));        // nothing finite
  cases[5].series.push_back(Line({0.0, 1.0, 2.0, 3.0}, {0.0, nan, 1.0, 0.0}));  // a gap
  cases[6].series.push_back(Line({0.0, 1.0}, {0.0, 0.0}));                   // all zero
  cases[6].zero_line = true;
  cases[7].series.push_back(Line({0.0, 1e9}, {-1e300, 1e300}));              // huge values
  cases[7].xlim = std::make_pair(0.0, 1.0);                                  // far outside xlim
  for (auto style : {LineStyle::kLine, LineStyle::kMarkers, LineStyle::kLineMarkers,
                     LineStyle::kDashed}) {
    for (const Axes& c : cases) {
      Figure f;
      f.width = 400;
      f.height = 300;
      Axes a = c;
      for (auto& s : a.series) s.style = style;
      a.equal_aspect = style == LineStyle::kMarkers;
      a.notes = {"note"};
      f.panels = {a, a};
      const cv::Mat img = Render(f);
      EXPECT_EQ(img.size(), cv::Size(400, 300));
    }
  }
  Figure none;  // no panels at all: a blank page
  EXPECT_EQ(Render(none).size(), cv::Size(1000, 700));
  Figure empty_axes;
  empty_axes.panels.resize(1);
  EXPECT_EQ(Render(empty_axes).size(), cv::Size(1000, 700));
}

TEST(Render, RejectsBadArguments) {
  Figure f;
  f.panels.resize(2);
  f.height_ratios = {1.0};
  EXPECT_THROW(Render(f), std::invalid_argument);
  f.height_ratios = {1.0, 0.0};
  EXPECT_THROW(Render(f), std::invalid_argument);
  f.height_ratios = {};
  f.panels[0].series.push_back(Line({0.0, 1.0}, {0.0}));
  EXPECT_THROW(Render(f), std::invalid_argument);
  Figure tiny;
  tiny.width = 10;
  EXPECT_THROW(Render(tiny), std::invalid_argument);
}

TEST(Render, StackedPanelsFollowHeightRatios) {
  Figure f;
  f.width = 600;
  f.height = 800;
  Axes top, bottom;
  top.series.push_back(Line({0.0, 1.0}, {0.0, 1.0}));
  bottom.series.push_back(Line({0.0, 1.0}, {0.0, 1.0}));
  f.panels = {top, bottom};
  f.height_ratios = {3.0, 1.0};
  const cv::Mat img = Render(f);
  // Count the axes-box rows along a vertical line through the image centre: the box edges are
  // black horizontal lines crossing it.
  std::vector<int> black_rows;
  for (int r = 0; r < img.rows; ++r) {
    const cv::Vec3b p = img.at<cv::Vec3b>(r, 15 * img.cols / 16);
    if (p[0] == 0 && p[1] == 0 && p[2] == 0) black_rows.push_back(r);
  }
  ASSERT_EQ(black_rows.size(), 4u);  // top and bottom edge of each box
  const double h_top = black_rows[1] - black_rows[0];
  const double h_bottom = black_rows[3] - black_rows[2];
  EXPECT_NEAR(h_top / h_bottom, 3.0, 0.1);
}

TEST(SavePng, WritesReadablePngAndNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / "wmrid_test_plot";
  fs::create_directories(dir);
  const fs::path path = dir / "figure.png";
  fs::remove(path);
  Figure f;
  f.width = 320;
  f.height = 240;
  Axes ax;
  ax.series.push_back(Line({0.0, 1.0}, {1.0, 0.0}));
  f.panels.push_back(ax);
  SavePng(f, path.string());
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  const cv::Mat back = cv::imread(path.string());
  EXPECT_EQ(back.size(), cv::Size(320, 240));
  fs::remove_all(dir);
}

TEST(SavePng, MissingFolderThrowsNamingPathAndLeavesNothing) {
  const fs::path dir = fs::temp_directory_path() / "wmrid_test_plot_missing_folder";
  fs::remove_all(dir);
  const std::string path = (dir / "figure.png").string();
  Figure f;
  f.panels.resize(1);
  try {
    SavePng(f, path);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

}  // namespace
}  // namespace wmrid::plot

#include "wmrid/report/html.hpp"

TEST(HtmlReport, EscapesAndKeepsStructure) {
  wmrid::report::HtmlReport r("a <b> & c");
  r.Heading("Calibration");
  r.Table({"name", "value"}, {{"gain <A/V>", "1.2675"}}, "cap");
  r.Image("plots/x.png", "fig \"1\"");
  const std::string html = r.Render();
  EXPECT_NE(html.find("<title>a &lt;b&gt; &amp; c</title>"), std::string::npos);
  EXPECT_NE(html.find("<td>gain &lt;A/V&gt;</td><td class=\"num\">1.2675</td>"), std::string::npos);
  EXPECT_NE(html.find("src=\"plots/x.png\""), std::string::npos);
  EXPECT_NE(html.find("alt=\"fig &quot;1&quot;\""), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
}
