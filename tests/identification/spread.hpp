// Seed spread of the equation-error estimate (the identification's acceptance on seeds): the joint runs of runs.hpp
// regenerated with different seeds of floor disturbance and sensor noise, fitted with one config;
// per estimated parameter the spread of the estimates against the reported sigma, and how often
// the 95 % interval covers the truth. Shared by the reduced test and bench/bench_identification.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "runs.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::test {

struct SpreadRow {
  std::string name;
  double truth = NAN;
  std::vector<double> values, stds;
  int covered = 0, seeds = 0;
  double Mean() const { double s = 0; for (double v : values) s += v; return s / static_cast<double>(values.size()); }
  double Spread() const {  // sample std of the estimates
    const double m = Mean();
    double s = 0;
    for (double v : values) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(values.size() - 1));
  }
  double RmsStd() const { double s = 0; for (double v : stds) s += v * v; return std::sqrt(s / static_cast<double>(stds.size())); }
  double Ratio() const { return RmsStd() / Spread(); }  // reported sigma / observed spread
  double Coverage() const { return static_cast<double>(covered) / seeds; }
};

inline double TruthValue(const RobotConfig& truth, const std::string& name) {
  RobotParams<double> p = truth.physical;
  p.load.present = true;
  if (name == id::kPendulumFrequencyName) return LoadPendulumFrequency(p);
  double v = NAN;
  id::ValueOf(p, name, &v);
  return v;
}

// Seeds first_seed, first_seed + 10, ... (each joint set uses 5 consecutive seeds).
// Seeds whose fit throws NotIdentifiable are listed in *failures and left out of the rows.
inline std::vector<SpreadRow> SeedSpread(std::uint64_t first_seed, int seeds, const id::IdentifyConfig& cfg,
                                         std::vector<std::string>* failures = nullptr) {
  const RobotConfig truth = Truth(), nominal = Nominal();
  std::map<std::string, SpreadRow> rows;
  std::vector<std::string> order;
  int done = 0;  // seeds fitted
  for (int s = 0; s < seeds; ++s) {
    const std::uint64_t seed = first_seed + 10 * static_cast<std::uint64_t>(s);
    auto logs = JointRuns(truth, nominal, seed);
    // At rest the robot is stuck and the disturbance never acts, so the swing release would repeat
    // bit for bit: its quantization error is random only through the release angle (+-5 %).
    logs.back() = MakeSwingRelease(truth, seed + 4, 0.1 * (1 + 0.05 * std::sin(static_cast<double>(seed))));
    id::FitResult r;
    try {
      r = id::EstimateEquationError(id::ConditionRuns(logs, nominal, cfg), nominal, cfg);
    } catch (const id::NotIdentifiable& e) {
      if (failures) failures->push_back("seed " + std::to_string(first_seed + 10 * static_cast<std::uint64_t>(s)) + ": " + e.what());
      continue;
    }
    auto add = [&](const id::Estimate& e) {
      if (!e.estimated) return;
      auto [it, fresh] = rows.try_emplace(e.name);
      SpreadRow& row = it->second;
      if (fresh) {
        row.name = e.name;
        row.truth = TruthValue(truth, e.name);
        order.push_back(e.name);
      }
      if (static_cast<int>(row.values.size()) > done) return;  // in parameters and base: once per seed
      row.values.push_back(e.value);
      row.stds.push_back(e.std);
      row.covered += std::abs(e.value - row.truth) <= 1.96 * e.std;
      ++row.seeds;
    };
    for (const auto& e : r.parameters) add(e);
    for (const auto& e : r.base) add(e);
    ++done;
  }
  std::vector<SpreadRow> out;
  for (const auto& n : order) out.push_back(rows[n]);
  return out;
}

}  // namespace wmrid::test
