// The solver's thread count from the environment (wmrid identify: --threads, else WMRID_THREADS,
// else the config's solver.threads).
#pragma once

namespace wmrid::id {

// WMRID_THREADS where it is set and not empty (an integer from 1 to 256), else `fallback`.
// Throws std::invalid_argument naming the variable and its value.
int SolverThreadsFromEnvironment(int fallback);

}  // namespace wmrid::id
