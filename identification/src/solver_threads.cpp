// The solver's thread count from the environment (solver_threads.hpp).
#include "wmrid/identification/solver_threads.hpp"

#include <charconv>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace wmrid::id {

int SolverThreadsFromEnvironment(int fallback) {
  const char* env = std::getenv("WMRID_THREADS");
  if (env == nullptr || *env == 0) return fallback;
  const std::string text(env);
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < 1 || v > 256)
    throw std::invalid_argument("WMRID_THREADS=" + text + ": the solver's thread count must be an integer from 1 to 256");
  return v;
}

}  // namespace wmrid::id
