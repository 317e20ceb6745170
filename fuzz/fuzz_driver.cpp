// libFuzzer entry point of one reader target; fuzz/CMakeLists.txt builds it once per target with
// WMRID_FUZZ_TARGET set to the target's name (see fuzz_inputs.hpp for what a target checks).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz_inputs.hpp"

#ifndef WMRID_FUZZ_TARGET
#error "WMRID_FUZZ_TARGET must name the target"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const wmrid::fuzz::Target* target = [] {
    const wmrid::fuzz::Target* t = wmrid::fuzz::FindTarget(WMRID_FUZZ_TARGET);
    if (!t) {
      std::fprintf(stderr, "fuzz: unknown target '%s'\n", WMRID_FUZZ_TARGET);
      std::abort();
    }
    return t;
  }();
  const std::string failure =
      wmrid::fuzz::RunOne(*target, std::string_view(reinterpret_cast<const char*>(data), size));
  if (!failure.empty()) {
    std::fprintf(stderr, "fuzz_%s: %s\n", WMRID_FUZZ_TARGET, failure.c_str());
    std::abort();
  }
  return 0;
}
