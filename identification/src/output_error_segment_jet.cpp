// A shooting segment's simulation in the Jet of its Jacobians (SegmentCost).
#include "output_error_segment.hpp"

namespace wmrid::id::oe {

template void SegmentModel::Raw<Jet>(const Jet*, const Jet*, const double*, Jet*) const;

}  // namespace wmrid::id::oe
