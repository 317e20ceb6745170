// Opening a YAML or JSON file through cv::FileStorage, safely: the one place that knows OpenCV
// 4.6's parser's habits (it needs a "%YAML:1.0" directive, prints to stderr on a missing file,
// loops for ever on some malformed shapes, and lets std::length_error out on others).
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace wmrid {

// Reads `path` (JSON when `json`, else YAML), strips a UTF-8 BOM, supplies the YAML directive when
// it is missing, rejects first, with their line and column, the shapes the parser hangs on or
// misreads (NUL bytes; in YAML anything after the end of the top-level collection: a line
// indented less than the document's first, content after "---" on its line or after "...", a
// second document) and turns every parser failure into an InputError naming the file and, when
// OpenCV reports one, the line. On return `fs` is open.
void OpenStructuredFile(const std::string& path, bool json, cv::FileStorage* fs);

}  // namespace wmrid
