#include "wmrid/datasets/error.hpp"

#include <utility>

namespace wmrid {
namespace {

std::string Describe(const std::string& file, int line, int column, const std::string& key,
                     const std::string& message) {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  s += ": ";
  if (!key.empty()) s += "key '" + key + "': ";
  return s + message;
}

}  // namespace

InputError::InputError(std::string file_in, int line_in, int column_in, std::string key_in,
                       const std::string& message_in)
    : std::runtime_error(Describe(file_in, line_in, column_in, key_in, message_in)),
      file(std::move(file_in)),
      line(line_in),
      column(column_in),
      key(std::move(key_in)),
      message(message_in) {}

}  // namespace wmrid
