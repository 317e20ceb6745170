// Scalar helpers shared by every model: value extraction and the smooth forms used wherever
// Ceres differentiates (STYLE.md: no abs, no sqrt at 0, no hard sign in differentiated code).
#pragma once

#include <cmath>
#include <type_traits>

namespace wmrid {

// The plain value of a double or of a ceres::Jet (whose value member is `a`), without
// including Ceres here: models/ depends on Eigen only.
template <typename T>
double Value(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else {
    return x.a;
  }
}

// Speed scale below which friction laws are smoothed [m/s at the contact].
// 1 mm/s: friction is at 70 % of its sliding value at 1 mm/s and 99.5 % at 1 cm/s.
inline constexpr double kSmoothSpeed_mps = 1e-3;

// |x| smoothed: sqrt(x^2 + eps^2); never zero, so its derivative exists everywhere.
template <typename T>
T SmoothAbs(const T& x, double eps) {
  using std::sqrt;
  return sqrt(x * x + T(eps * eps));
}

// sign(x) smoothed: x / sqrt(x^2 + eps^2).
template <typename T>
T SmoothSign(const T& x, double eps) {
  return x / SmoothAbs(x, eps);
}

}  // namespace wmrid
