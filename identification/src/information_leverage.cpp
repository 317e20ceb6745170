// The cluster jackknife's leverage test (information_internal.hpp).
#include <Eigen/Eigenvalues>

#include "information_internal.hpp"

namespace wmrid::id::detail {

double LargestEigenvalueModulus(const Eigen::MatrixXd& X) {
  const Eigen::VectorXcd lev = X.eigenvalues();
  return lev.cwiseAbs().maxCoeff();
}

}  // namespace wmrid::id::detail
