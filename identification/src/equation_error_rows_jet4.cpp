// The equation error's residual rows for the narrow Jet of the residual blocks (their Jacobians
// when at most 4 parameters are estimated).
#include "equation_error_rows.hpp"

namespace wmrid::id::ee {

template void RawRows<NarrowJet>(const ParamTable&, const NarrowJet*, const NarrowJet&, const ConditionedRun&, int, int,
                                 std::vector<NarrowJet>[3]);
template bool ChunkResidual::operator()<NarrowJet>(NarrowJet const* const*, NarrowJet*) const;

}  // namespace wmrid::id::ee
