// The JSON every result is serialised to (DESIGN.md §7): nlohmann-json with the keys in the order
// they are set, numbers in shortest round-trip form, NaN and infinities as null.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace wmrid {

using Json = nlohmann::ordered_json;

// Two-space indented text, invalid UTF-8 in strings (e.g. a file name) replaced, not thrown on.
inline std::string DumpJson(const Json& j) {
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

// {"value": v, "std": s}, the vocabulary of estimates.
inline Json ValueStdJson(double value, double std) { return Json{{"value", value}, {"std", std}}; }
inline Json ValueStdJson(const std::vector<double>& value, const std::vector<double>& std) {
  return Json{{"value", value}, {"std", std}};
}

}  // namespace wmrid
