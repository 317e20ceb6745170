// The closed-loop runner (thesis §6.2, §7.3.1): at each control sample the controller reads the
// sensors and writes the two DAC voltages, held for one period while the plant is integrated;
// every sample becomes one row of a DESIGN.md §4 run log.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "wmrid/datasets/run_log.hpp"
#include "wmrid/models/params.hpp"
#include "wmrid/models/plant.hpp"

namespace wmrid {

// What a controller sees at sample k (time t_s = k T).
struct ControlSample {
  int k;
  double t_s;
  PlantMeasurement measurement;
};

// DAC voltages for the left and right drives.
struct DacCommand {
  double left_V = 0;
  double right_V = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string Name() const = 0;
  virtual DacCommand Update(const ControlSample& sample) = 0;
};

// Replays a fixed DAC table (open loop); zero after its end.
class ReplayController : public Controller {
 public:
  ReplayController(std::vector<double> left_V, std::vector<double> right_V, std::string name = "open-loop")
      : left_(std::move(left_V)), right_(std::move(right_V)), name_(std::move(name)) {}
  std::string Name() const override { return name_; }
  DacCommand Update(const ControlSample& s) override {
    const auto k = static_cast<std::size_t>(s.k);
    if (k >= left_.size()) return {};
    return {left_[k], right_[k]};
  }

 private:
  std::vector<double> left_, right_;
  std::string name_;
};

// Desired trajectory columns written into the log for scoring (all empty = none).
struct DesiredColumns {
  std::vector<double> s_m, psi_rad, u1_mps, u6_radps;
};

struct RunOptions {
  std::uint64_t seed = 1;
  int samples = 0;                       // control samples to run
  std::string trajectory = "custom";
  std::string synthetic_note;            // how the log was made (command line), for its metadata
  PlantState initial;                    // at rest at the origin unless set
  PlantOptions plant;
  const DesiredColumns* desired = nullptr;  // sampled at the same instants, padded with the last value
};

struct RunResult {
  RunLog log;
  std::vector<PlantState> states;        // true plant state at each sample (for tests and plots)
  int peak_clamped_samples = 0;
  int over_continuous_samples = 0;
  double peak_current_A[2] = {0, 0};     // largest |I| per drive
  int dac_clamped_samples = 0;           // samples with a DAC channel at its end code (+-range)
  double peak_dac_V[2] = {0, 0};         // largest |DAC volts| written per drive
};

RunResult RunClosedLoop(const RobotConfig& plant, Controller& controller, const RunOptions& options);

}  // namespace wmrid
