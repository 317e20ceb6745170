// wmrid as a library: calibrate the shipped bench data and identify CONCIC III from its logged
// runs through the entry points that `wmrid calibrate all` and `wmrid identify` call.
//
//   build/examples/wmrid_example_identify [DATA] [SCRATCH]
//
// DATA is the data folder (default datasets/concic3, run from the project root); the calibration
// file is written into SCRATCH (default: the system's temporary folder). Prints the identified
// base combinations and parameters with their sigma. Exit 2 on bad input, 3 without a usable result.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

#include "wmrid/calibration/calibrate.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/pipeline.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  const std::string data = argc > 1 ? argv[1] : "datasets/concic3";
  const fs::path scratch = argc > 2 ? fs::path(argv[2]) : fs::temp_directory_path();
  try {
    // 1. The bench calibrations: every AMP_*.csv and Set_*.csv of the folder, fitted, written.
    namespace cal = wmrid::calibration;
    const cal::CalibrateResult calibration = cal::Calibrate(cal::ReadBenchFolder(data + "/calibration"));
    const std::string calibration_file = (scratch / "wmrid_example_calibration.yaml").string();
    cal::WriteCalibration(calibration_file, calibration);

    // 2. The identification request: the nominal model with the calibration applied, every logged
    //    run of the folder (sorted by name), the default config and estimator.
    wmrid::id::IdentifyRequest request;
    request.reference = wmrid::ReadParams(data + "/nominal.yaml");
    wmrid::ApplyParamOverlay(calibration_file, request.reference);
    request.calibration = wmrid::id::ReadCalibrationCovariance(calibration_file);  // its covariance goes into sigma
    request.config = wmrid::id::DefaultConfig();
    std::vector<fs::path> logs;
    for (const auto& entry : fs::directory_iterator(data + "/runs"))
      if (entry.path().extension() == ".csv") logs.push_back(entry.path());
    std::sort(logs.begin(), logs.end());
    for (const auto& path : logs) request.runs.push_back({path.stem().string(), wmrid::ReadRunLog(path.string())});

    // 3. One call; the result holds the estimates, their sigma, the diagnostics and the warnings.
    const wmrid::id::IdentifyResult result = wmrid::id::Identify(request);
    std::printf("identified from %d runs:\n", result.fitted_runs);
    std::set<std::string> shown;  // a base combination may be a table entry too
    for (const auto* estimates : {&result.fit.parameters, &result.fit.base})
      for (const auto& e : *estimates)
        if (e.estimated && shown.insert(e.name).second)
          std::printf("  %-36s %12.6g +- %.2g (nominal %.6g)\n", e.name.c_str(), e.value, e.std, e.nominal);
    for (const auto& w : result.warnings) std::printf("  warning %s: %s\n", w.kind.c_str(), w.message.c_str());
    return 0;
  } catch (const wmrid::InputError& e) {
    std::fprintf(stderr, "bad input: %s\n", e.what());
    return 2;
  } catch (const wmrid::NoUsableResult& e) {
    std::fprintf(stderr, "no usable result: %s\n", e.what());
    return 3;
  }
}
