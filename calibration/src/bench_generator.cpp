#include "wmrid/calibration/bench_generator.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "wmrid/datasets/csv.hpp"
#include "wmrid/models/rng.hpp"

namespace wmrid::calibration {
namespace {

// Nearest multiple of the resolution, as k / (1 / res) so the shortest text is the meter's digits.
double Quantize(double v, double res) {
  const double inv = std::round(1.0 / res);
  return std::round(v * inv) / inv;
}

// Distinct integers in [0, n) chosen by the rng, among those that pass `ok`.
template <typename Ok>
std::vector<std::size_t> Pick(Rng& rng, std::size_t n, int count, Ok ok) {
  std::vector<std::size_t> out;
  for (int tries = 0; static_cast<int>(out.size()) < count && tries < 10000; ++tries) {
    const std::size_t i = static_cast<std::size_t>(rng.Next() % n);
    if (ok(i) && std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
  }
  if (static_cast<int>(out.size()) < count) throw std::invalid_argument("GenerateBench: no room for the outliers");
  return out;
}

std::vector<std::pair<std::string, std::string>> Meta(std::uint64_t seed, const std::string& what) {
  return {{"synthetic", "SYNTHETIC " + what + " generated from the truth plant by 'wmrid calibrate generate' "
                        "(see README.md); not a measurement"},
          {"seed", std::to_string(seed)}};
}

BenchFile Amplifier(const DriveParams<double>& d, const char* name, const char* serial, int channel,
                    std::uint64_t seed, const BenchSpec& s, Rng& rng) {
  std::vector<double> Vset;
  std::vector<std::string> branch;
  const int steps = static_cast<int>(std::lround(s.amp_max_V / s.amp_step_V));
  for (int k = 0; k <= steps; ++k) { Vset.push_back(k * s.amp_step_V); branch.push_back("up"); }
  for (int k = steps - 1; k >= -steps; --k) { Vset.push_back(k * s.amp_step_V); branch.push_back("down"); }
  for (int k = -steps + 1; k <= 0; ++k) { Vset.push_back(k * s.amp_step_V); branch.push_back("up"); }
  const std::size_t n = Vset.size();
  std::vector<double> V(n), I(n), p9(n), p8(n), Itrue(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = Vset[i] + s.amp_reference_noise_V * rng.Normal();
    const double it = std::clamp(d.amplifier_gain_A_per_V * v + d.amplifier_offset_A, -d.peak_current_A, d.peak_current_A);
    Itrue[i] = it;
    V[i] = Quantize(v, s.volt_resolution_V);
    I[i] = Quantize(it + s.amp_current_noise_A * rng.Normal(), s.amp_resolution_A);
    p9[i] = Quantize(s.pin9_gain * v + s.pin9_offset_V + s.pin_noise_V * rng.Normal(), s.volt_resolution_V);
    p8[i] = Quantize(it / s.pin8_A_per_V + s.pin_noise_V * rng.Normal(), s.volt_resolution_V);
  }
  // A misread units digit of the ammeter, away from the clamp and from zero.
  // Drawn after all the noise, so turning them off leaves every other reading as it was.
  const auto bad = Pick(rng, n, s.outliers ? s.amp_outliers : 0, [&](std::size_t i) {
    return std::fabs(Itrue[i]) > 3.0 && std::fabs(Itrue[i]) < d.peak_current_A - 2.0;
  });
  for (std::size_t i : bad) I[i] = Quantize(I[i] + ((rng.Next() & 1) ? 1.0 : -1.0), s.amp_resolution_A);

  CsvTable t;
  t.metadata = {{"amplifier", name}, {"serial", serial}, {"channel", std::to_string(channel)}};
  for (auto& m : Meta(seed, "DAC - amplifier calibration (current mode, resistive-inductive load)")) t.metadata.push_back(m);
  t.header = {"dac_V", "current_A", "pin9_V", "pin8_V", "branch"};
  t.numbers["dac_V"] = V;
  t.numbers["current_A"] = I;
  t.numbers["pin9_V"] = p9;
  t.numbers["pin8_V"] = p8;
  t.texts["branch"] = branch;
  return {std::string(name) + ".csv", FormatCsv(t)};
}

BenchFile Noload(const DriveParams<double>& d, const char* set, int dir, std::uint64_t seed, const BenchSpec& s,
                 Rng& rng) {
  if (s.noload_points < 5) throw std::invalid_argument("GenerateBench: noload_points must be >= 5");
  const auto& c = dir > 0 ? d.noload_forward_A : d.noload_reverse_A;
  std::vector<double> V, I, w, werr;
  for (int k = 0; k < s.noload_points; ++k) {
    const double speed = s.noload_min_speed_radps +
                         (s.noload_max_speed_radps - s.noload_min_speed_radps) * k / (s.noload_points - 1);
    const double wt = dir * speed;
    const double it = c[0] + c[1] * wt + c[2] * wt * wt;
    const double vt = it * d.armature_resistance_ohm + d.torque_constant_Nm_per_A * wt;
    V.push_back(Quantize(vt + s.noload_voltage_noise_V * rng.Normal(), s.volt_resolution_V));
    I.push_back(Quantize(it + s.noload_current_noise_A * rng.Normal(), s.amp_resolution_A));
    const double wm = Quantize(wt * (1.0 + s.tachometer_rel_error * rng.Normal()), s.tachometer_resolution_radps);
    w.push_back(wm);
    werr.push_back(Quantize(s.tachometer_rel_error * std::fabs(wm) + s.tachometer_resolution_radps, 1e-4));
  }
  const int count = 1 + static_cast<int>(rng.Next() % 2);
  const auto bad = Pick(rng, I.size(), s.outliers ? count : 0, [](std::size_t) { return true; });
  for (std::size_t i : bad) I[i] = Quantize(I[i] + ((rng.Next() & 1) ? s.outlier_A : -s.outlier_A), s.amp_resolution_A);

  std::vector<std::pair<std::string, std::string>> meta = {
      {"motor_set", set},
      {"direction", dir > 0 ? "forward" : "reverse"},
      {"armature_resistance_ohm", FormatNumber(d.armature_resistance_ohm)},
      {"gear_ratio", FormatNumber(d.gear_ratio)}};
  for (auto& m : Meta(seed, "no-load run (voltage mode, wheel off the ground, hand tachometer)")) meta.push_back(m);
  return {std::string(set) + (dir > 0 ? "_forward.csv" : "_reverse.csv"),
          FormatCsv(meta, {"voltage_V", "current_A", "wheel_speed_radps", "wheel_speed_err_radps"}, {V, I, w, werr})};
}

}  // namespace

std::vector<BenchFile> GenerateBench(const RobotConfig& truth, std::uint64_t seed, const BenchSpec& spec) {
  if (!(spec.amp_step_V > 0) || !(spec.amp_max_V >= 3 * spec.amp_step_V)) {
    throw std::invalid_argument("GenerateBench: amplifier sweep needs amp_max_V >= 3 steps");
  }
  const auto& L = truth.physical.left;
  const auto& R = truth.physical.right;
  // One stream per file, so changing one file's spec does not reshuffle the others.
  auto stream = [seed](std::uint64_t k) { return Rng(seed * 0x9E3779B97F4A7C15ULL + k); };
  std::vector<BenchFile> out;
  { Rng r = stream(1); out.push_back(Amplifier(L, "AMP_A", "9413-55986", 0, seed, spec, r)); }
  { Rng r = stream(2); out.push_back(Amplifier(R, "AMP_B", "9413-55987", 1, seed, spec, r)); }
  { Rng r = stream(3); out.push_back(Noload(L, "Set_A", +1, seed, spec, r)); }
  { Rng r = stream(4); out.push_back(Noload(L, "Set_A", -1, seed, spec, r)); }
  { Rng r = stream(5); out.push_back(Noload(R, "Set_B", +1, seed, spec, r)); }
  { Rng r = stream(6); out.push_back(Noload(R, "Set_B", -1, seed, spec, r)); }
  return out;
}

}  // namespace wmrid::calibration
