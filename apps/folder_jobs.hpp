// The two folder jobs the demo runs as the command line would, writing the same files, quietly:
// `calibrate all --dir D --out O --plot-dir P` and `identify --log-dir D --out O --report R`.
#pragma once

#include <string>

#include "wmrid/calibration/calibrate.hpp"
#include "wmrid/identification/pipeline.hpp"

namespace wmrid::app {

calibration::CalibrateResult CalibrateBenchFolder(const std::string& dir, const std::string& out,
                                                  const std::string& plot_dir);  // cmd_calibrate.cpp
id::IdentifyResult IdentifyLogFolder(const std::string& params, const std::string& calibration,
                                     const std::string& log_dir, const std::string& out,
                                     const std::string& report);                 // cmd_identify.cpp

}  // namespace wmrid::app
