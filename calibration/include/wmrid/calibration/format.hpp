// Numbers as the calibration's text, figures and reports print them.
#pragma once

#include <string>

namespace wmrid::calibration {

// Decimals that show a sigma to its second significant digit (4 for a zero or non-finite sigma).
int DecimalsForStd(double std);
// `value` with `decimals` decimals, never "-0.000".
std::string FormatFixed(double value, int decimals);
// "1.26752 +/- 0.00011": the value to the decimal of the sigma's second significant digit.
std::string FormatValueStd(double value, double std);

}  // namespace wmrid::calibration
