// InputError: every problem with user input (files, their lines, cells and keys) that the
// datasets layer finds. apps/ turns it into exit status 2 (DESIGN.md §7).
// NoUsableResult: a library job ran on valid input but has no result to give (not identifiable,
// infeasible, the solver failed); apps/ turns it into exit status 3.
#pragma once

#include <stdexcept>
#include <string>

namespace wmrid {

// what() is "file:line:column: message", "file:line: message", "file: key 'a.b': message" or
// "file: message", depending on which of line, column and key are known (0 / "" when not).
struct InputError : std::runtime_error {
  InputError(std::string file, int line, int column, std::string key, const std::string& message);

  std::string file;
  int line = 0;
  int column = 0;
  std::string key;
  std::string message;  // the message alone, without the location prefix
};

// what() says why there is no result, in the words the command line prints after "no usable result:".
struct NoUsableResult : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace wmrid
