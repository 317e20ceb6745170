#include "wmrid/datasets/structured_file.hpp"

#include <cctype>
#include <stdexcept>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

// Line and text of a FileStorage parse error: "...(LINE): message" in e.func or e.msg.
bool FindLineMark(const std::string& s, int* line, std::string* message) {
  for (auto close = s.rfind("): "); close != std::string::npos && close > 0;
       close = close > 0 ? s.rfind("): ", close - 1) : std::string::npos) {
    std::size_t open = close;
    while (open > 0 && std::isdigit(static_cast<unsigned char>(s[open - 1]))) --open;
    if (open == close || open == 0 || s[open - 1] != '(') continue;
    *line = std::stoi(s.substr(open, close - open));
    const std::size_t start = close + 3;
    *message = s.substr(start, s.find_first_of("'\n", start) - start);
    return true;
  }
  return false;
}

void DescribeCvError(const cv::Exception& e, int* line, std::string* message) {
  if (FindLineMark(e.func, line, message) || FindLineMark(e.msg, line, message)) return;
  *line = 0;
  *message = e.err.empty() ? std::string("cannot parse") : e.err;
}

}  // namespace

void OpenStructuredFile(const std::string& path, bool json, cv::FileStorage* fs) {
  std::string text = ReadFileBytes(path);
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw InputError(path, 0, 0, "", "empty file");
  // Shapes that hang OpenCV 4.6's parser in an endless loop (found by fuzz_params_yaml, see
  // fuzz/pending/README.md): NUL bytes, and content after a "---" document marker on its line.
  for (std::size_t i = 0, line = 1, start = 0; i < text.size(); ++i) {
    if (text[i] == '\0') {
      throw InputError(path, static_cast<int>(line), static_cast<int>(i - start + 1), "", "NUL byte in a text file");
    }
    if (i == start && !json && text.compare(i, 3, "---") == 0) {
      const auto end = text.find('\n', i);
      const std::string rest = text.substr(i + 3, end == std::string::npos ? std::string::npos : end - i - 3);
      if (rest.find_first_not_of(" \t\r") != std::string::npos) {
        throw InputError(path, static_cast<int>(line), 4, "", "nothing may follow the '---' document marker on its line");
      }
    }
    if (text[i] == '\n') {
      ++line;
      start = i + 1;
    }
  }
  int added_lines = 0;
  if (!json) {
    // OpenCV detects YAML by its directive and accepts only the "%YAML:1.x" spelling.
    if (text.compare(0, 5, "%YAML") == 0) {
      text.replace(0, text.find('\n'), "%YAML:1.0");
    } else if (text.compare(0, 3, "---") == 0) {
      text.insert(0, "%YAML:1.0\n");
      added_lines = 1;
    } else {
      text.insert(0, "%YAML:1.0\n---\n");
      added_lines = 2;
    }
  } else if (text[first] != '{') {
    int line = 1;
    for (std::size_t i = 0; i < first; ++i) line += text[i] == '\n';
    throw InputError(path, line, 0, "", "expected a JSON object starting with '{'");
  }
  const char* kind = !json ? "malformed YAML: " : "malformed JSON: ";
  try {
    fs->open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY |
                         (!json ? cv::FileStorage::FORMAT_YAML : cv::FileStorage::FORMAT_JSON));
  } catch (const cv::Exception& e) {
    int line = 0;
    std::string message;
    DescribeCvError(e, &line, &message);
    throw InputError(path, line > added_lines ? line - added_lines : 0, 0, "", kind + message);
  } catch (const std::exception& e) {
    // OpenCV 4.6's parser lets std::length_error out on some malformed input (an empty key in
    // a flow map, e.g. "{a: 1, : 2}"): still the file's fault, not ours.
    throw InputError(path, 0, 0, "", std::string(kind) + "cannot parse (" + e.what() + ")");
  }
  if (!fs->isOpened()) throw InputError(path, 0, 0, "", std::string(kind) + "cannot parse");
}

}  // namespace wmrid
