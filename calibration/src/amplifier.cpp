#include "wmrid/calibration/amplifier.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid::calibration {
namespace {

int ColumnOf(const CsvTable& t, const std::string& name) {
  for (std::size_t i = 0; i < t.header.size(); ++i) {
    if (t.header[i] == name) return static_cast<int>(i) + 1;
  }
  return 0;
}

std::size_t Distinct(const std::vector<double>& v) { return std::set<double>(v.begin(), v.end()).size(); }

bool FitSubset(const std::vector<double>& x, const std::vector<double>& y, const std::vector<std::size_t>& idx,
               const FitOptions& options, LineFit* out, std::string* why) {
  std::vector<double> xs, ys;
  for (std::size_t i : idx) {
    xs.push_back(x[i]);
    ys.push_back(y[i]);
  }
  out->index = idx;
  return FitPolynomial(xs, ys, 2, 0, options, &out->fit, why);
}

bool Fittable(const std::vector<double>& x, const std::vector<std::size_t>& idx) {
  std::vector<double> xs;
  for (std::size_t i : idx) xs.push_back(x[i]);
  return xs.size() >= 3 && Distinct(xs) >= 2;
}

}  // namespace

double TwoSidedNormalQuantile(double confidence) {
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("confidence must be in (0, 1)");
  // Solve erfc(z / sqrt 2) = 1 - confidence by bisection: monotone, no library quantile needed.
  const double target = 1.0 - confidence;
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (std::erfc(mid / std::sqrt(2.0)) > target) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

AmplifierData ReadAmplifierData(const std::string& path) {
  CsvReadOptions opt;
  opt.required = {"dac_V", "current_A"};
  opt.text_columns = {"branch"};
  opt.min_rows = 3;
  const CsvTable t = ReadCsv(path, opt);
  AmplifierData d;
  d.path = path;
  d.name = t.Meta("amplifier").value_or("");
  d.serial = t.Meta("serial").value_or("");
  d.channel = t.Meta("channel").value_or("");
  d.drive = t.Meta("drive").value_or("");
  d.drive_line = t.MetaLine("drive");
  d.dac_V = t.Column("dac_V");
  d.current_A = t.Column("current_A");
  if (t.Has("pin9_V")) d.pin9_V = t.Column("pin9_V");
  if (t.Has("pin8_V")) d.pin8_V = t.Column("pin8_V");
  d.line = t.row_line;
  d.current_column = ColumnOf(t, "current_A");
  if (t.Has("branch")) {
    const auto& b = t.TextColumn("branch");
    const int col = ColumnOf(t, "branch");
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (b[i] == "up") d.branch.push_back(+1);
      else if (b[i] == "down") d.branch.push_back(-1);
      else throw InputError(path, t.row_line[i], col, "", "branch must be 'up' or 'down', not '" + b[i] + "'");
    }
  }
  return d;
}

std::string AmplifierDrive(const AmplifierData& data, const BenchDrives& drives) {
  std::string why;
  const std::string drive = TellDrive(data.path, data.drive, data.drive_line, "amplifier", data.name, drives, &why);
  if (!drive.empty()) return drive;
  if (drives.Has("left") && drives.Has("right") && drives.names.size() == 2) {
    throw InputError(data.path, 0, 0, "amplifier",
                     data.name.empty() ? "metadata '# amplifier:' is missing (AMP_A or AMP_B; or pass --drive)"
                                       : "unknown amplifier '" + data.name + "' (AMP_A or AMP_B; or pass --drive)");
  }
  throw InputError(data.path, 0, 0, "drive", why + "; or pass --drive");
}

bool FitAmplifier(const AmplifierData& d, const AmplifierFitOptions& options, AmplifierFit* out, std::string* why) {
  const std::size_t n = d.dac_V.size();
  if (n != d.current_A.size()) throw std::invalid_argument("FitAmplifier: columns differ in length");
  AmplifierFit r;
  const std::vector<double>& V = d.dac_V;
  const std::vector<double>& I = d.current_A;

  // Candidates for the clamp: per polarity, points within the tolerance of the clamp level. A
  // clamp is a current that stays put while the DAC voltage changes, so its level is the highest
  // current reached (within the tolerance) at two or more distinct DAC voltages; a single misread
  // point above it (an outlier of the line fit) does not move it. Without such a plateau the
  // level is the extreme current.
  std::vector<int> pole(n, 0);  // +1 / -1 candidate on that side's clamp
  for (int s : {+1, -1}) {
    double ext = 0.0;
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (s * V[i] > 0 && (!any || s * I[i] > ext)) {
        ext = s * I[i];
        any = true;
      }
    }
    if (!any) continue;
    std::vector<std::size_t> side;
    for (std::size_t i = 0; i < n; ++i) {
      if (s * V[i] > 0) side.push_back(i);
    }
    std::sort(side.begin(), side.end(), [&](std::size_t a, std::size_t b) { return s * I[a] > s * I[b]; });
    for (std::size_t a : side) {
      bool plateau = false;
      for (std::size_t b : side) {
        if (V[b] != V[a] && std::fabs(I[b] - I[a]) <= options.saturation_tolerance_A) plateau = true;
      }
      if (plateau) {
        ext = s * I[a];
        break;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (s * V[i] > 0 && std::fabs(s * I[i] - ext) <= options.saturation_tolerance_A) pole[i] = s;
    }
  }
  std::vector<std::size_t> rest;
  std::set<double> plateau_pos, plateau_neg;
  for (std::size_t i = 0; i < n; ++i) {
    if (pole[i] == 0) rest.push_back(i);
    else (pole[i] > 0 ? plateau_pos : plateau_neg).insert(V[i]);
  }
  const bool flat = plateau_pos.size() >= 2 || plateau_neg.size() >= 2;
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  if (!Fittable(V, rest)) {
    if (flat) {
      throw InputError(d.path, 0, 0, "current_A",
                       "all " + std::to_string(n) + " points are on the amplifier's current clamp (the current "
                       "does not change with the DAC voltage): nothing below the clamp to fit");
    }
    rest = all;
  }
  LineFit pre;
  if (!FitSubset(V, I, rest, options.fit, &pre, why)) return false;
  const double s = std::max(pre.fit.robust_scale, 1e-12);
  const double threshold = std::max(options.saturation_sigmas * s, options.saturation_tolerance_A);
  std::vector<std::size_t> kept;
  std::vector<double> clamp_pos, clamp_neg;
  for (std::size_t i = 0; i < n; ++i) {
    const double pred = pre.fit.Eval(V[i]);
    if (pole[i] != 0 && pole[i] * (pred - I[i]) > threshold) {
      r.saturated.push_back(i);
      (pole[i] > 0 ? clamp_pos : clamp_neg).push_back(std::fabs(I[i]));
    } else {
      kept.push_back(i);
    }
  }
  if (!Fittable(V, kept)) {
    throw InputError(d.path, 0, 0, "current_A",
                     std::to_string(kept.size()) + " unsaturated points (of " + std::to_string(n) +
                         ") cannot determine the 2 coefficients of the line (all points saturated?)");
  }
  if (!FitSubset(V, I, kept, options.fit, &r.line, why)) return false;
  if (!(r.line.fit.coef[1] > 0)) {
    throw InputError(d.path, 0, 0, "current_A",
                     "the fitted amplifier gain is " + FormatNumber(r.line.fit.coef[1]) +
                         " A/V: the current must rise with the DAC voltage (gain_A_per_V > 0; current or DAC sign "
                         "flipped?)");
  }

  const auto mean = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m += x;
    return m / static_cast<double>(v.size());
  };
  if (!clamp_pos.empty()) r.clamp_positive_A = mean(clamp_pos);
  if (!clamp_neg.empty()) r.clamp_negative_A = -mean(clamp_neg);
  if (clamp_pos.size() + clamp_neg.size() >= 2) {
    std::vector<double> both = clamp_pos;
    both.insert(both.end(), clamp_neg.begin(), clamp_neg.end());
    const double m = mean(both);
    double ss = 0;
    for (double x : both) ss += (x - m) * (x - m);
    // Readings on the clamp vary only by the meter's resolution: floor the spread at 0.01 A / sqrt 12.
    const double sd = std::max(std::sqrt(ss / static_cast<double>(both.size() - 1)), 0.01 / std::sqrt(12.0));
    r.clamp_std_A = sd / std::sqrt(static_cast<double>(both.size()));
  }

  if (options.hysteresis) {
    std::vector<std::size_t> up, down;
    if (!d.branch.empty()) {
      for (std::size_t i : kept) (d.branch[i] > 0 ? up : down).push_back(i);
    }
    if (d.branch.empty()) {
      r.warnings.push_back(d.path + ": no 'branch' column: hysteresis not tested");
    } else if (!Fittable(V, up) || !Fittable(V, down)) {
      r.warnings.push_back(d.path + ": only one branch ('" + std::string(up.size() >= down.size() ? "up" : "down") +
                           "') has enough unsaturated points: hysteresis not tested");
    } else {
      LineFit fu, fd;
      if (!FitSubset(V, I, up, options.fit, &fu, why)) return false;
      if (!FitSubset(V, I, down, options.fit, &fd, why)) return false;
      r.hysteresis_offset_A = fu.fit.coef[0] - fd.fit.coef[0];
      r.hysteresis_offset_std_A = std::hypot(fu.fit.std[0], fd.fit.std[0]);
      r.hysteresis_gain_A_per_V = fu.fit.coef[1] - fd.fit.coef[1];
      r.hysteresis_gain_std_A_per_V = std::hypot(fu.fit.std[1], fd.fit.std[1]);
      const double z = TwoSidedNormalQuantile(options.confidence);
      r.hysteresis_ci_low_A = r.hysteresis_offset_A - z * r.hysteresis_offset_std_A;
      r.hysteresis_ci_high_A = r.hysteresis_offset_A + z * r.hysteresis_offset_std_A;
      r.hysteresis_significant = r.hysteresis_ci_low_A > 0 || r.hysteresis_ci_high_A < 0;
      r.up = std::move(fu);
      r.down = std::move(fd);
    }
  }

  if (!d.pin9_V.empty()) {
    LineFit f;
    if (Fittable(V, all) && FitSubset(V, d.pin9_V, all, options.fit, &f, why)) r.pin9 = std::move(f);
    else r.warnings.push_back(d.path + ": pin9_V could not be fitted");
  }
  if (!d.pin8_V.empty()) {
    LineFit f;
    if (Fittable(d.pin8_V, all) && FitSubset(d.pin8_V, I, all, options.fit, &f, why)) r.pin8 = std::move(f);
    else r.warnings.push_back(d.path + ": pin8_V could not be fitted");
  }
  *out = std::move(r);
  return true;
}

}  // namespace wmrid::calibration
