// The JSON of an identification (DESIGN.md §7; `wmrid identify --json` and the report's
// identification.json): one serialiser of the result struct. Non-finite numbers are null; objects
// keep the order of DESIGN.md §7 (ordered_json).
#pragma once

#include <nlohmann/json.hpp>

#include "wmrid/identification/pipeline.hpp"

namespace wmrid::id {

nlohmann::ordered_json ToJson(const IdentifyResult& result);

}  // namespace wmrid::id
