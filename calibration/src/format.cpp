#include "wmrid/calibration/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace wmrid::calibration {

int DecimalsForStd(double std) {
  if (!(std > 0) || !std::isfinite(std)) return 4;
  return std::clamp(1 - static_cast<int>(std::floor(std::log10(std))), 0, 12);
}

std::string FormatFixed(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  std::string s = b;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

std::string FormatValueStd(double value, double std) {
  const int d = DecimalsForStd(std);
  return FormatFixed(value, d) + " +/- " + FormatFixed(std, d);
}

}  // namespace wmrid::calibration
