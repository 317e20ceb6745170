// The bench calibration as one library call (`wmrid calibrate amp | noload | all`): the data
// already read (ReadAmplifierData, ReadNoloadData), the fit options; the result holds every fit,
// the calibration file's content, and what the command line, the demo and the Python module show.
//
// Errors: std::invalid_argument for two amplifier files of one drive or a bad option,
// wmrid::NoUsableResult naming the file for a fit without a usable result.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/calibration_output.hpp"
#include "wmrid/calibration/noload.hpp"
#include "wmrid/datasets/json.hpp"

namespace wmrid::calibration {

struct CalibrateRequest {
  std::vector<AmplifierData> amplifiers;  // at most one per drive
  std::vector<NoloadData> noload;         // files of one motor set are merged into one fit
  std::optional<Side> drive;              // every file is for this drive (default: its metadata)
  AmplifierFitOptions amplifier;          // its `fit` is also the no-load and back-EMF fits' loss
  // `calibrate all`: every drive of the robot must end with its amplifier line and both no-load
  // curves, unless `allow_missing` (then the missing ones are listed as a warning).
  bool require_every_drive = false;
  bool allow_missing = false;
  std::vector<std::string> not_used;      // files of the folder it did not read, to report them
};

struct AmplifierCalibration {
  AmplifierData data;
  Side side = Side::kLeft;
  AmplifierFit fit;
  std::string name;                       // the file's amplifier name, else its stem
};

struct NoloadCalibration {
  NoloadData data;
  Side side = Side::kLeft;
  NoloadFit fit;
};

struct CalibrateResult {
  std::vector<AmplifierCalibration> amplifiers;
  std::vector<NoloadCalibration> noload;
  CalibrationOutput output;               // the calibration file (WriteCalibration)
  std::vector<std::string> warnings;
  std::vector<std::string> not_used, missing;
  bool all = false;                       // from `calibrate all` (not_used / missing are reported)
};

CalibrateResult Calibrate(const CalibrateRequest& request);

// The request of `calibrate all`: the folder's AMP_*.csv and Set_*.csv read (sorted by name),
// every other entry listed in `not_used`, every drive required. Throws InputError naming the
// folder when it is not one or holds neither kind of file.
CalibrateRequest ReadBenchFolder(const std::string& folder);

// How the σ of every fit are computed (the JSON's "std_note" and the text's last line).
extern const char* const kStdNote;

// The JSON of DESIGN.md §7 (`fits` by dotted name, the fits in detail under `amplifiers` and
// `noload`); `outputs` lists the files the caller wrote (calibration, plots).
Json ToJson(const CalibrateResult& result, const Json& outputs = Json::object());
std::string FormatText(const CalibrateResult& result);

// The calibration file's text parameters: robot "concic3", a description naming kStdNote.
void WriteCalibration(const std::string& path, const CalibrateResult& result);

}  // namespace wmrid::calibration
