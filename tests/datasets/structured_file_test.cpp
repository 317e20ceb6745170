// OpenStructuredFile's YAML pre-check: what OpenCV 4.6's parser hangs on or misreads is refused
// with its line and column before OpenCV sees it. Every rejected text here would otherwise hang
// the test (the first ones) or read as something else than the file says (the rest).
#include <gtest/gtest.h>

#include <string>

#include "test_util.hpp"
#include "wmrid/datasets/structured_file.hpp"

namespace wmrid {
namespace {

using test::Expected;
using test::ExpectInputError;
using test::ScratchDir;

void Open(const std::string& path) {
  cv::FileStorage fs;
  OpenStructuredFile(path, false, &fs);
}

void ExpectRejected(const std::string& text, int line, int column, const std::string& message_part) {
  ScratchDir dir;
  const std::string p = dir.Write("f.yaml", text);
  ExpectInputError([&] { Open(p); }, Expected{p, line, column, "", message_part});
}

// The top level ends at a line indented less than its first; OpenCV then skips three characters
// as if they were a "---" marker and spins on the '-' after them.
TEST(StructuredFile, LineIndentedLessThanTheDocumentIsRefused) {
  ExpectRejected("     e: [3, . ]\naII-\n]\n", 2, 1, "indented less than the first line of the document (column 6)");
  ExpectRejected("# comment\n      forward: [0.55, 0.029]\n      reverse: [-0.53, 0.028]\n    aII-like, not the set.\n"
                 "robot: concic3\n",
                 4, 5, "the YAML parser would end the document here");
  // Without the '-' it does not hang but silently drops the rest: {a: 1}.
  ExpectRejected("  a: 1\nabc\n  b: 2\n", 2, 1, "indented less than the first line");
  // After the "---" (the file's or the one the opener adds) a '%' line is content, not a directive.
  ExpectRejected("  %x: 1\nabc-\nd\n", 2, 1, "indented less than the first line");
  ExpectRejected("# comment\n---\n  a: 1\nb-\n", 4, 1, "indented less than the first line");
}

TEST(StructuredFile, OneDocumentPerFile) {
  ExpectRejected("a: 1\n...\n-x\nb: 2\n", 3, 1, "content after the '...' document end marker");
  ExpectRejected("a: 1\n...-\n", 2, 4, "content after the '...' document end marker");
  ExpectRejected("---\n  ...- a\n  - b\n", 2, 6, "content after the '...' document end marker");
  ExpectRejected("a: 1\n---\nb: 2\n", 2, 1, "a second '---' document marker");
  ExpectRejected("%YAML:1.0\n---\n---\na: 1\n", 3, 1, "a second '---' document marker");
  ExpectRejected("--- a: 1\nb: 2\n", 1, 4, "nothing may follow the '---' document marker on its line");
}

TEST(StructuredFile, FlowTopLevelEndsAtItsBracket) {
  ExpectRejected("{a: 1}\nxyz-\nb\n", 2, 1, "content after the end of the top-level collection");
  ExpectRejected("{a: [1, \"x]\"]} b: 2\n", 1, 16, "content after the end of the top-level collection");
  ExpectRejected("!!str {}-}\n-x\nb\n", 1, 1, "a type tag on the top-level node");  // a tagged flow map
  ExpectRejected("[1, 2,]\n", 1, 7, "a ',' before ']'");           // OpenCV leaves the ']' unread
  ExpectRejected("{a: 1, : 2}\n", 1, 8, "an empty key");            // OpenCV: std::length_error
  ExpectRejected("{a: [1, 2}\n", 1, 10, "'}' where ']' was expected");
  ExpectRejected("{a: 'it\n", 1, 5, "a quoted string must end on its line");
  ExpectRejected("{a: [1,\n  2\n", 1, 5, "'[' is never closed");
}

TEST(StructuredFile, WellFormedDocumentsOpen) {
  ScratchDir dir;
  for (const std::string& text : {
           std::string("a: 1\nb:\n  c: [1,\n     2]\n  d: {e: f}\n"),
           std::string("%YAML:1.0\n---\n# comment\n  a: 1\n  b: 2\n... # end\n# after\n"),
           std::string("a: 1\r\nb: 2\r\n"),
           std::string("# comment before the marker\n---\na: 1\n"),
           std::string("  - 1\n  - 2\n"),
           std::string("{a: [1, \"x,]}\", 'it''s', -2.5e3 # comment\n ], b: {c: d}}\n...\n"),
       }) {
    const std::string p = dir.Write("ok.yaml", text);
    EXPECT_NO_THROW(Open(p)) << text;
  }
  for (const char* shipped : {"datasets/concic3/nominal.yaml", "datasets/concic3/truth.yaml",
                              "datasets/concic3/identify.yaml"}) {
    EXPECT_NO_THROW(Open(shipped)) << shipped;
  }
}

}  // namespace
}  // namespace wmrid
