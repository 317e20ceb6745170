// The bench calibration as one library call (`wmrid calibrate amp | noload | all`): the data
// already read (ReadAmplifierData, ReadNoloadData), the fit options; the result holds every fit,
// the calibration file's content, and what the command line, the demo and the Python module show.
//
// The drives are CONCIC III's (left, right) or a robot description's motors (drives.hpp); each file
// is for the drive its metadata name, or the request's `drive`.
//
// Errors: std::invalid_argument for two amplifier files of one drive, a `drive` the robot lacks or
// a bad option, InputError for a file whose metadata name no drive, wmrid::NoUsableResult naming
// the file for a fit without a usable result.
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
  std::vector<NoloadData> noload;         // files of one drive are merged into one fit
  BenchDrives drives;                     // the robot's (default CONCIC III's left and right)
  std::optional<std::string> drive;       // every file is for this drive (default: its metadata)
  AmplifierFitOptions amplifier;          // its `fit` is also the no-load and back-EMF fits' loss
  // `calibrate all`: every drive of the robot must end with its amplifier line and both no-load
  // curves, unless `allow_missing` (then the missing ones are listed as a warning).
  bool require_every_drive = false;
  bool allow_missing = false;
  std::vector<std::string> not_used;      // files of the folder it did not read, to report them
  std::vector<std::string> not_used_why;  // why, per entry of not_used (empty: CONCIC III's file names)
};

struct AmplifierCalibration {
  AmplifierData data;
  std::string drive;
  AmplifierFit fit;
  std::string name;                       // the file's amplifier name, else its stem
};

struct NoloadCalibration {
  NoloadData data;
  std::string drive;
  NoloadFit fit;
};

struct CalibrateResult {
  std::vector<AmplifierCalibration> amplifiers;
  std::vector<NoloadCalibration> noload;
  CalibrationOutput output;               // the calibration file (WriteCalibration)
  std::vector<std::string> warnings;
  std::vector<std::string> not_used, not_used_why, missing;
  bool all = false;                       // from `calibrate all` (not_used / missing are reported)
};

CalibrateResult Calibrate(const CalibrateRequest& request);

// The request of `calibrate all` for CONCIC III: the folder's AMP_*.csv and Set_*.csv read (sorted
// by name), every other entry listed in `not_used`, every drive required. Throws InputError naming
// the folder when it is not one or holds neither kind of file.
CalibrateRequest ReadBenchFolder(const std::string& folder);
// The same for the drives of a robot description (`calibrate all --robot`), by each file's
// metadata, never by its name: a .csv with `# amplifier:` (or a `# drive:` and a dac_V column) is
// an amplifier file, one with `# motor_set:` (or a `# drive:` and a voltage_V column) a no-load
// run; its drive is TellDrive's. Every other entry, and a bench file whose drive the metadata do
// not tell, is listed in `not_used` with the reason in `not_used_why`. Throws InputError naming a
// file and its key `drive` for a motor the robot lacks, or the folder as ReadBenchFolder.
CalibrateRequest ReadBenchFolder(const std::string& folder, const BenchDrives& drives);

// The files a request reads (amplifier files, then no-load runs), e.g. to keep outputs off them.
std::vector<std::string> InputPaths(const CalibrateRequest& request);

// How the σ of every fit are computed (the JSON's "std_note" and the text's last line).
extern const char* const kStdNote;

// The JSON of DESIGN.md §7 (`fits` by dotted name, the fits in detail under `amplifiers` and
// `noload`); `outputs` lists the files the caller wrote (calibration, plots).
Json ToJson(const CalibrateResult& result, const Json& outputs = Json::object());
std::string FormatText(const CalibrateResult& result);
// The folder's entries `calibrate all` did not use, one a line with why (empty when none).
std::string NotUsedText(const CalibrateResult& result);

// The calibration file (calibration_output.hpp): robot as the request's drives say, a description
// naming kStdNote.
void WriteCalibration(const std::string& path, const CalibrateResult& result);

}  // namespace wmrid::calibration
