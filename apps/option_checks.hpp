// Option values CLI11 would accept too freely: it wraps "--seed -1" to 2^64 - 1 and saturates
// values past 2^64. Seeds are read strictly here.
#pragma once

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

namespace wmrid::app {

// A decimal integer in [0, 2^64 - 1], digits only; throws CLI::ValidationError naming the option.
inline std::uint64_t ParseSeed(const std::string& option, const std::string& text) {
  const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE) {
    throw CLI::ValidationError(option, "'" + text + "' is not a seed: give a whole number from 0 to 18446744073709551615");
  }
  return static_cast<std::uint64_t>(v);
}

// A number as the user would write it back ("nan", "-10", "1e+09"), for messages.
inline std::string ShowValue(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

inline CLI::Option* AddSeedOption(CLI::App* app, const std::string& name, std::uint64_t* seed,
                                  const std::string& description) {
  return app->add_option_function<std::string>(
      name, [name, seed](const std::string& s) { *seed = ParseSeed(name, s); }, description);
}

}  // namespace wmrid::app
