#include "wmrid/datasets/structured_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string_view>
#include <vector>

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

// OpenCV 4.6's YAML parser (persistence_yml.cpp, YAMLParser::parse) reads one top-level
// collection and, when anything but the end of the file follows it, skips three characters on
// the assumption that they are a "---" or "..." marker. What follows is then misread (a second
// document is silently dropped, "  a: 1\nxyz\n" reads as {a: 1}) or, when the character after
// those three is a '-' that does not start "---", the parser loops for ever on it
// (fuzz/regressions/params_yaml/opencv_hang_2.yaml). A block top level ends at the first line
// indented less than its first line, or at a "..." line; a flow one at its closing bracket. This
// finds that end the way OpenCV does and rejects anything after it but comments and a final
// "...": one document per file. Content after the "---" marker on its line is the commonest
// case (the top level then starts indented and the next line ends it) and has its own message.
// Within a top-level flow collection it also rejects what OpenCV misreads: an empty key (it
// throws std::length_error) and a trailing comma before ']' (the ']' is left unread).
class YamlDocumentCheck {
 public:
  YamlDocumentCheck(const std::string& path, const std::string& text, int added_lines)
      : path_(path), text_(text), added_lines_(added_lines) {}

  void Run() const {
    bool marker = false;
    for (std::size_t pos = 0; pos < text_.size(); pos = LineEnd(pos) + 1) {
      const std::size_t first = FirstOnLine(pos);
      if (first == std::string::npos) continue;
      if (!marker && text_[first] == '%') continue;  // a directive: OpenCV ignores the rest of its line
      if (text_.compare(first, 3, "---") == 0) {
        if (marker) Fail(first, "a second '---' document marker: a file holds one document");
        if (!BlankToEndOfLine(first + 3)) Fail(first + 3, "nothing may follow the '---' document marker on its line");
        marker = true;
        continue;
      }
      if (text_.compare(first, 3, "...") == 0) return AfterTopLevel(first);  // an empty document, ended
      // A tag moves the top level to the node after it ("!!str {}" is a flow map); its syntax has
      // forms this check does not follow, and no wmrid file starts with one.
      if (text_[first] == '!') Fail(first, "a type tag on the top-level node is not supported");
      if (text_[first] == '{' || text_[first] == '[') return AfterTopLevel(Flow(first));
      return Block(pos, first);
    }
  }

 private:
  static bool Printable(char c) { return static_cast<unsigned char>(c) >= 0x20; }  // OpenCV's cv_isprint

  std::size_t LineEnd(std::size_t pos) const {
    const std::size_t eol = text_.find('\n', pos);
    return eol == std::string::npos ? text_.size() : eol;
  }
  // The first character of the line starting at `pos` that is not a space, or npos when the line
  // is blank or a comment (as OpenCV's skipSpaces sees it: '\r' ends a line).
  std::size_t FirstOnLine(std::size_t pos) const {
    std::size_t i = pos;
    while (i < text_.size() && text_[i] == ' ') ++i;
    if (i == text_.size() || text_[i] == '\n' || text_[i] == '\r' || text_[i] == '#') return std::string::npos;
    return i;
  }
  bool BlankToEndOfLine(std::size_t i) const {
    while (i < text_.size() && text_[i] == ' ') ++i;
    return i == text_.size() || text_[i] == '\n' || text_[i] == '\r' || text_[i] == '#';
  }

  [[noreturn]] void Fail(std::size_t at, const std::string& message) const {
    const std::size_t nl = at == 0 ? std::string::npos : text_.rfind('\n', at - 1);
    const std::size_t column = at - (nl == std::string::npos ? 0 : nl + 1) + 1;
    const auto line = 1 + std::count(text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(at), '\n');
    throw InputError(path_, static_cast<int>(line) - added_lines_, static_cast<int>(column), "", message);
  }

  // A block top level whose first line starts at `pos` with its first character at `first`.
  void Block(std::size_t pos, std::size_t first) const {
    const std::size_t indent = first - pos;
    for (pos = LineEnd(pos) + 1; pos < text_.size(); pos = LineEnd(pos) + 1) {
      const std::size_t f = FirstOnLine(pos);
      if (f == std::string::npos || f - pos > indent) continue;
      if (text_.compare(f, 3, "---") == 0) Fail(f, "a second '---' document marker: a file holds one document");
      if (text_.compare(f, 3, "...") == 0) return AfterTopLevel(f);
      if (f - pos < indent) {
        Fail(f, "line indented less than the first line of the document (column " + std::to_string(indent + 1) +
                    "): the YAML parser would end the document here and misread the rest");
      }
    }
  }

  // After the end of the top level (`end`, or a "..." marker there): comments, blank lines and one
  // final "..." only.
  void AfterTopLevel(std::size_t end) const {
    std::size_t i = SkipBlank(end);
    if (i == text_.size()) return;
    if (text_.compare(i, 3, "...") == 0) {
      const std::size_t j = SkipBlank(i + 3);
      if (j != text_.size()) Fail(j, "content after the '...' document end marker: a file holds one document");
      return;
    }
    Fail(i, "content after the end of the top-level collection: a file holds one document");
  }

  // Spaces, line ends and comments, as OpenCV's skipSpaces; stops at anything else.
  std::size_t SkipBlank(std::size_t i) const {
    while (i < text_.size()) {
      const char c = text_[i];
      if (c == ' ' || c == '\n' || c == '\r') {
        ++i;
      } else if (c == '#') {
        i = LineEnd(i);
      } else {
        break;
      }
    }
    return i;
  }
  std::size_t SkipBlankInFlow(std::size_t i, std::size_t open) const {
    i = SkipBlank(i);
    if (i == text_.size()) Fail(open, std::string("'") + text_[open] + "' is never closed");
    if (!Printable(text_[i])) {
      Fail(i, text_[i] == '\t' ? "tab character (YAML indents with spaces)" : "control character");
    }
    return i;
  }

  // A flow collection starting at `open` ('{' or '['), as YAMLParser::parseValue reads it (an
  // explicit stack, so that deep nesting cannot overflow ours); returns the index after its
  // closing bracket. Scalars are skipped the way OpenCV delimits them; what it would refuse on
  // the way is refused here, which is all the same to the caller.
  std::size_t Flow(std::size_t open) const {
    struct Level {
      std::size_t open;
      int elements;
    };
    std::vector<Level> stack{{open, 0}};
    std::size_t i = open + 1;
    while (!stack.empty()) {
      const std::size_t at = stack.back().open;
      const char close = text_[at] == '{' ? '}' : ']';
      i = SkipBlankInFlow(i, at);
      if (text_[i] == '}' || text_[i] == ']') {
        if (text_[i] != close) Fail(i, std::string("'") + text_[i] + "' where '" + close + "' was expected");
        stack.pop_back();
        ++i;
        continue;
      }
      if (stack.back().elements++ > 0) {
        if (text_[i] != ',') Fail(i, "missing ',' between the elements");
        i = SkipBlankInFlow(i + 1, at);
        if (close == ']' && text_[i] == ']') Fail(i, "a ',' before ']': the YAML parser misreads a trailing comma");
      }
      if (close == '}') i = SkipBlankInFlow(FlowKey(i), at);
      if (text_[i] == '{' || text_[i] == '[') {
        stack.push_back({i, 0});
        ++i;
      } else {
        i = FlowScalar(i);
      }
    }
    return i;
  }

  std::size_t FlowKey(std::size_t i) const {
    if (text_[i] == '-') Fail(i, "a key may not start with '-'");
    std::size_t colon = i;
    while (colon < text_.size() && Printable(text_[colon]) && text_[colon] != ':') ++colon;
    if (colon == text_.size() || text_[colon] != ':') Fail(i, "missing ':' after the key");
    std::size_t end = colon;
    while (end > i && text_[end - 1] == ' ') --end;
    if (end == i) Fail(i, "an empty key");
    return colon + 1;
  }

  std::size_t FlowScalar(std::size_t i) const {
    const char c = text_[i];
    const char d = i + 1 < text_.size() ? text_[i + 1] : '\0';
    const auto digit = [](char x) { return x >= '0' && x <= '9'; };
    const auto alnum = [&](char x) { return digit(x) || (x >= 'a' && x <= 'z') || (x >= 'A' && x <= 'Z'); };
    if (c == '!') Fail(i, "type tags are not supported in a top-level flow collection");
    if (c == '\'' || c == '"') return FlowQuoted(i);
    // A number ends where strtod stops (a comment may follow it without a space); a word at ',',
    // '}' or ']'.
    const bool number = digit(c) || ((c == '-' || c == '+') && (digit(d) || d == '.')) || (c == '.' && alnum(d));
    const std::string_view stops = number ? " ,}]#" : ",}]";
    std::size_t end = i;
    while (end < text_.size() && Printable(text_[end]) && stops.find(text_[end]) == std::string_view::npos) ++end;
    if (end == i) Fail(i, "a value is missing");
    return end;
  }

  // A quoted string ends on its line. Only the escapes whose length OpenCV reads right are taken.
  std::size_t FlowQuoted(std::size_t open) const {
    const char q = text_[open];
    for (std::size_t i = open + 1;; ++i) {
      if (i == text_.size() || !Printable(text_[i])) Fail(open, "a quoted string must end on its line");
      if (text_[i] == q) {
        if (q == '\'' && i + 1 < text_.size() && text_[i + 1] == '\'') {
          ++i;
          continue;
        }
        return i + 1;
      }
      if (q == '"' && text_[i] == '\\') {
        if (i + 1 == text_.size() || std::string_view("\"\\'nrt").find(text_[i + 1]) == std::string_view::npos) {
          Fail(i, "unsupported escape in a quoted string (\\\" \\\\ \\' \\n \\r \\t)");
        }
        ++i;
      }
    }
  }

  const std::string& path_;
  const std::string& text_;
  int added_lines_;
};

// Whether the first line with content (not blank, a comment or a directive) is a "---" marker.
bool StartsWithMarker(const std::string& text) {
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t first = text.find_first_not_of(' ', pos);
    if (first == std::string::npos) return false;
    const char c = text[first];
    if (c != '\n' && c != '\r' && c != '#' && c != '%') return text.compare(first, 3, "---") == 0;
    const std::size_t eol = text.find('\n', first);
    if (eol == std::string::npos) return false;
    pos = eol + 1;
  }
  return false;
}

}  // namespace

void OpenStructuredFile(const std::string& path, bool json, cv::FileStorage* fs) {
  std::string text = ReadFileBytes(path);
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw InputError(path, 0, 0, "", "empty file");
  // NUL bytes end OpenCV's lines early and hang its YAML parser (fuzz_params_yaml).
  for (std::size_t i = 0, line = 1, start = 0; i < text.size(); ++i) {
    if (text[i] == '\0') {
      throw InputError(path, static_cast<int>(line), static_cast<int>(i - start + 1), "", "NUL byte in a text file");
    }
    if (text[i] == '\n') {
      ++line;
      start = i + 1;
    }
  }
  int added_lines = 0;
  if (!json) {
    // OpenCV detects YAML by its directive and accepts only the "%YAML:1.x" spelling; a "---"
    // is added only where the file has none before its content (OpenCV reads a second one as a
    // value).
    if (text.compare(0, 5, "%YAML") == 0) {
      text.replace(0, text.find('\n'), "%YAML:1.0");
    } else if (StartsWithMarker(text)) {
      text.insert(0, "%YAML:1.0\n");
      added_lines = 1;
    } else {
      text.insert(0, "%YAML:1.0\n---\n");
      added_lines = 2;
    }
    // On the text OpenCV will see, whose first added_lines lines are ours.
    YamlDocumentCheck(path, text, added_lines).Run();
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

namespace {

std::string List(const std::set<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

}  // namespace

void StructuredReader::Fail(const std::string& key, const std::string& message) const {
  throw InputError(path, 0, 0, key, message);
}

std::string StructuredReader::Join(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

void StructuredReader::Keys(const cv::FileNode& n, const std::string& where, const std::set<std::string>& allowed) const {
  if (!n.isMap()) Fail(where, "expected a map");
  for (const auto& child : n) {
    const std::string k = child.name();
    if (!allowed.count(k)) Fail(Join(where, k), "unknown key (expected one of: " + List(allowed) + ")");
  }
}

std::string StructuredReader::Str(const cv::FileNode& n, const std::string& key) const {
  if (integers_as_words && n.isInt()) return std::to_string(static_cast<int>(n));
  if (!n.isString()) Fail(key, "expected a word");
  return n.string();
}

double StructuredReader::Num(const cv::FileNode& n, const std::string& key) const {
  if (!n.isReal() && !n.isInt()) Fail(key, "expected a number");
  const double v = n.real();
  if (!std::isfinite(v)) Fail(key, "expected a finite number");
  return v;
}

double StructuredReader::Pos(const cv::FileNode& n, const std::string& key) const {
  const double v = Num(n, key);
  if (!(v > 0)) Fail(key, "expected a positive number");
  return v;
}

int StructuredReader::Int(const cv::FileNode& n, const std::string& key, int lo, int hi) const {
  const double v = Num(n, key);
  if (v != std::floor(v) || v < lo || v > hi)
    Fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

bool StructuredReader::Bool(const cv::FileNode& n, const std::string& key) const {
  if (n.isInt()) {
    const int v = static_cast<int>(n);
    if (v == 0 || v == 1) return v == 1;
  }
  if (n.isString()) {
    const std::string s = n.string();
    if (s == "true") return true;
    if (s == "false") return false;
  }
  Fail(key, "expected true or false");
}

std::string StructuredReader::OneOf(const cv::FileNode& n, const std::string& key,
                                    const std::set<std::string>& words) const {
  const std::string s = Str(n, key);
  if (!words.count(s)) Fail(key, "'" + s + "' is not one of: " + List(words));
  return s;
}

std::vector<std::string> StructuredReader::Words(const cv::FileNode& n, const std::string& key) const {
  if (!n.isSeq() || n.size() == 0) Fail(key, "expected a non-empty list of names");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(Str(n[static_cast<int>(i)], key + "[" + std::to_string(i) + "]"));
  return out;
}

cv::FileNode StructuredReader::Seq(const cv::FileNode& n, const std::string& key) const {
  if (!n.isSeq() || n.size() == 0) Fail(key, "expected a non-empty list");
  return n;
}

}  // namespace wmrid
