// Synthetic bench measurements for the calibrations of thesis Appendix B, generated from a truth
// parameter file (datasets/concic3/truth.yaml): what the shipped datasets/concic3/calibration/
// folder holds, reproduced bit for bit from the seed (wmrid::Rng, shortest round-trip numbers);
// or from any robot description's truth, one amplifier and two no-load files per motor.
//
// Amplifier (current mode): the reference is ramped 0 -> +max -> -max -> 0 in steps, each point
// labelled with the direction of the ramp (up: V increasing); the true current is
// clamp(g V + o, +-peak_current_A); the meters read V to 0.001 V and I to 0.01 A (§B.2) on top of a
// small reading noise; pin 9 reads back the reference (gain and offset below), pin 8 is the current
// monitor (A per V below). Neither pin scale is in the thesis: they are the generator's choices.
//
// No-load runs (voltage mode, wheel off the ground): at a set of steady wheel speeds w the current
// is the truth's no-load current I0(w) (forward curve for w > 0, reverse for w < 0) and the applied
// voltage V = I R_a + K_t w; V and I are read on the meters, w on a hand tachometer with a
// relative error, written as `wheel_speed_err_radps`.
//
// Each file then gets its gross outliers: a misread meter (the current's units or tenths digit
// misread), at points chosen by the seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/models/params.hpp"

namespace wmrid::calibration {

struct BenchSpec {
  // Amplifier sweep. Beyond the DAC's +-10 V (a bench reference) so the 25 A clamp is in the data.
  double amp_max_V = 22.0;
  double amp_step_V = 1.0;
  double amp_reference_noise_V = 0.0003;  // reading noise of the voltmeter before its resolution
  double amp_current_noise_A = 0.008;     // amplifier ripple + ammeter reading noise
  double pin9_gain = 1.0, pin9_offset_V = 0.002;  // reference read-back
  double pin_noise_V = 0.0008;            // reading noise on the pins (their own voltmeter readings)
  double pin8_A_per_V = 6.0;              // current monitor scale
  int amp_outliers = 2;
  // No-load runs, per direction.
  int noload_points = 20;
  double noload_min_speed_radps = 0.8, noload_max_speed_radps = 16.0;
  double noload_voltage_noise_V = 0.0005;
  double noload_current_noise_A = 0.008;  // brush ripple + ammeter reading noise
  double tachometer_rel_error = 0.005;    // 1-sigma relative error of the hand tachometer
  double tachometer_resolution_radps = 0.01;
  double outlier_A = 0.3;                 // size of a misread tenths digit on the no-load ammeter
  bool outliers = true;                   // false: the same files without the misread points
  // Meter resolution (§B.2).
  double volt_resolution_V = 0.001, amp_resolution_A = 0.01;
};

struct BenchFile {
  std::string name;     // e.g. "AMP_A.csv"
  std::string content;  // the whole CSV
};

// The six files AMP_A, AMP_B, Set_A_forward, Set_A_reverse, Set_B_forward, Set_B_reverse
// (left drive -> A, right -> B). Throws std::invalid_argument for a spec that cannot make them.
std::vector<BenchFile> GenerateBench(const RobotConfig& truth, std::uint64_t seed, const BenchSpec& spec = {});

// Any robot description: per motor <m> of `truth`, in its order, AMP_<m>.csv, Set_<m>_forward.csv
// and Set_<m>_reverse.csv, each with the metadata `# drive: <m>` (calibrate all --robot maps them
// by it) and, in its synthetic label, the command that regenerates it (`truth_path` and the seed).
// The amplifier sweep reaches 10 % past each motor's clamp (at least spec.amp_max_V). Streams are
// per file as above (motor m: 3m + 1 .. 3m + 3), so the files are regenerated bit for bit.
std::vector<BenchFile> GenerateBench(const RobotFile& truth, const std::string& truth_path, std::uint64_t seed,
                                     const BenchSpec& spec = {});

// Writes every file into the existing folder `out_dir` (named --out-dir in messages), each whole,
// after checking that none would replace one of `inputs`; returns the paths written.
std::vector<std::string> WriteBench(const std::vector<BenchFile>& files, const std::string& out_dir,
                                    const std::vector<NamedPath>& inputs);

}  // namespace wmrid::calibration
