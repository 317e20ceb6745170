// One input of each reader fuzz target, shared by the libFuzzer drivers (fuzz_driver.cpp) and the
// GoogleTest replay of the corpora (tests/reliability/test_fuzz_regressions.cpp), so a crash found
// by fuzzing replays through exactly the same code in the normal GCC build.
//
// The contract every target checks: the reader either returns a valid object or reports the
// problem as wmrid::InputError or std::invalid_argument. Anything else (another exception type, a
// reader that accepts an input its own writer then refuses or changes on a re-read, a non-finite
// value in an accepted object) is a failure; crashes, leaks and hangs are caught by the
// sanitizers and libFuzzer's -timeout around it.
//
// Adding a reader is one line in the table of fuzz_inputs.cpp and one wmrid_fuzz_target() line in
// fuzz/CMakeLists.txt; its seeds go in fuzz/corpus/<name>/.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace wmrid::fuzz {

struct Target {
  const char* name;                    // fuzz/corpus/<name>/, fuzz/regressions/<name>/, binary fuzz_<name>
  void (*one)(std::string_view bytes); // feeds the bytes to the reader; throws on a reported error
};

// Every target, in a fixed order.
const std::vector<Target>& Targets();
// nullptr for an unknown name.
const Target* FindTarget(std::string_view name);

// Runs one input: "" when the outcome is acceptable (a valid object, InputError or
// std::invalid_argument), otherwise what went wrong.
std::string RunOne(const Target& target, std::string_view bytes);

}  // namespace wmrid::fuzz
