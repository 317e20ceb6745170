// Opening a YAML or JSON file through cv::FileStorage, safely: the one place that knows OpenCV
// 4.6's parser's habits (it needs a "%YAML:1.0" directive, prints to stderr on a missing file,
// loops for ever on some malformed shapes, and lets std::length_error out on others).
#pragma once

#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <vector>

namespace wmrid {

// Reads `path` (JSON when `json`, else YAML), strips a UTF-8 BOM, supplies the YAML directive when
// it is missing, rejects first, with their line and column, the shapes the parser hangs on or
// misreads (NUL bytes; in YAML anything after the end of the top-level collection: a line
// indented less than the document's first, content after "---" on its line or after "...", a
// second document) and turns every parser failure into an InputError naming the file and, when
// OpenCV reports one, the line. On return `fs` is open.
void OpenStructuredFile(const std::string& path, bool json, cv::FileStorage* fs);

// Typed reads of the nodes of a file opened by OpenStructuredFile. Each checks the node's type and
// domain and throws InputError naming `path` and the dotted key it is given ("solver.threads",
// "csv.channels[2].unit").
struct StructuredReader {
  std::string path;
  // Str (and OneOf, Words) take an integer as its decimal text: a CSV column given by number.
  bool integers_as_words = false;

  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;
  // `where` joined with `key` by a dot ("" + "rate_hz" is "rate_hz").
  static std::string Join(const std::string& where, const std::string& key);
  // `n` is a map whose keys are all in `allowed`.
  void Keys(const cv::FileNode& n, const std::string& where, const std::set<std::string>& allowed) const;
  std::string Str(const cv::FileNode& n, const std::string& key) const;
  double Num(const cv::FileNode& n, const std::string& key) const;  // finite
  double Pos(const cv::FileNode& n, const std::string& key) const;  // finite, > 0
  int Int(const cv::FileNode& n, const std::string& key, int lo, int hi) const;  // whole, in [lo, hi]
  bool Bool(const cv::FileNode& n, const std::string& key) const;  // true, false, 1 or 0
  std::string OneOf(const cv::FileNode& n, const std::string& key, const std::set<std::string>& words) const;
  std::vector<std::string> Words(const cv::FileNode& n, const std::string& key) const;  // non-empty list
  cv::FileNode Seq(const cv::FileNode& n, const std::string& key) const;  // non-empty list
};

}  // namespace wmrid
