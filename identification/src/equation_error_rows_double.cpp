// The equation error's residual rows for double (residuals without derivatives, EvaluateRaw, the swing meat).
#include "equation_error_rows.hpp"

namespace wmrid::id::ee {

template void RawRows<double>(const ParamTable&, const double*, const double&, const ConditionedRun&, int, int, std::vector<double>[3]);
template bool ChunkResidual::operator()<double>(double const* const*, double*) const;

}  // namespace wmrid::id::ee
