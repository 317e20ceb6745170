// Parameter files of DESIGN.md §3: YAML (.yaml, .yml) or JSON (.json), read through
// cv::FileStorage, nested by the dotted names of the schema tables ForEachPhysical() and
// ForEachConfig() in models/params.hpp (the only place the keys are listed). 3-vectors are
// sequences. Top level: `robot` (string, required), `description` (optional string),
// `load.present` (0/1 or true/false), an optional `std` map mirroring the same names, and an
// optional `covariance` section (a calibration file's, calibration_output.hpp) that these readers
// pass over.
//
// OpenCV 4.6 rejects YAML without a `%YAML:1.0` directive; the reader adds it when absent, so
// hand-written files need none. The writer emits the text itself (shortest round-trip numbers,
// which FileStorage's writer does not give) with the directive, so plain cv::FileStorage reads
// its output too. Integers in a file are read by FileStorage as 32-bit ints: the writer never
// emits a number without '.' or 'e', so a written value re-reads as the same double.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "wmrid/models/params.hpp"

namespace wmrid {

// Optional standard deviations, by dotted name (one value per element of the parameter).
struct ParamStd {
  std::map<std::string, std::vector<double>> std;
};

// A complete file: every key of the schema is required. Throws InputError naming the file and the
// key (or the line, for a malformed file).
RobotConfig ReadParams(const std::string& path, ParamStd* std_out = nullptr);

// A partial file (e.g. calibration output) over `config`: keys present overwrite, unknown keys are
// errors, and the result is re-validated. `config` is left unchanged when it throws. Standard
// deviations in the file are merged into *std_out.
void ApplyParamOverlay(const std::string& path, RobotConfig& config, ParamStd* std_out = nullptr);

// `ext` is "yaml", "yml" or "json" (a leading '.' is allowed). `only_keys` writes a partial file
// with `robot` and just those dotted names (schema names, or "description" / "load.present").
// Throws std::invalid_argument for an unknown extension or key, a std entry of the wrong size,
// or values that would not read back (non-finite numbers).
std::string FormatParams(const RobotConfig& config, const std::string& ext, const ParamStd* std = nullptr,
                         const std::vector<std::string>* only_keys = nullptr);
// FormatParams by the extension of `path`, then WriteFileAtomic.
void WriteParams(const std::string& path, const RobotConfig& config, const ParamStd* std = nullptr,
                 const std::vector<std::string>* only_keys = nullptr);

// Every numeric dotted name of the schema (physical, then config), in schema order, with its
// element count and domain.
struct ParamKey {
  std::string name;
  int count;
  Domain domain;
};
std::vector<ParamKey> ParamSchema();

}  // namespace wmrid
