// Figures like thesis Figs. B.1 - B.6: the points by branch or direction, the fitted curve, the
// equation with its sigma in a notes box, and a residual panel underneath.
#pragma once

#include <string>

#include <utility>
#include <vector>

#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/calibrate.hpp"
#include "wmrid/calibration/noload.hpp"
#include "wmrid/report/plot.hpp"

namespace wmrid::report {

using calibration::AmplifierData;
using calibration::AmplifierFit;
using calibration::NoloadData;
using calibration::NoloadFit;

plot::Figure AmplifierFigure(const AmplifierData& data, const AmplifierFit& fit);
// One direction of a motor set (+1 forward, -1 reverse); the fit must hold that direction.
plot::Figure NoloadFigure(const NoloadData& data, const NoloadFit& fit, int direction);
// The back-EMF line V - I R_a = K_t w over both directions.
plot::Figure TorqueConstantFigure(const NoloadData& data, const NoloadFit& fit);

// Every figure of a calibration, with its file name: "<amplifier>.png", "<set>_<direction>.png",
// "<set>_torque_constant.png" (characters other than letters, digits, '_' and '-' become '_').
std::vector<std::pair<std::string, plot::Figure>> CalibrationFigures(const calibration::CalibrateResult& result);

}  // namespace wmrid::report
