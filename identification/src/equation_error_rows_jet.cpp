// The equation error's residual rows for the residual blocks' Jet (their Jacobians).
#include "equation_error_rows.hpp"

namespace wmrid::id::ee {

template void RawRows<Jet>(const ParamTable&, const Jet*, const Jet&, const ConditionedRun&, int, int, std::vector<Jet>[3]);
template bool ChunkResidual::operator()<Jet>(Jet const* const*, Jet*) const;

}  // namespace wmrid::id::ee
