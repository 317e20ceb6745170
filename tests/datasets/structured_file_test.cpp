// OpenStructuredFile's YAML pre-check: what OpenCV 4.6's parser hangs on or misreads is refused
// with its line and column before OpenCV sees it. Every rejected text here would otherwise hang
// the test (the first ones) or read as something else than the file says (the rest).
#include <gtest/gtest.h>

#include <string>
#include <vector>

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

// StructuredReader: the typed reads every structured-file reader shares, each failure naming the
// file and the dotted key it was given.
struct Reads {
  ScratchDir dir;
  std::string path;
  cv::FileStorage fs;
  explicit Reads(const std::string& yaml) : path(dir.Write("r.yaml", yaml)) { OpenStructuredFile(path, false, &fs); }
  cv::FileNode operator[](const char* key) const { return fs.root()[key]; }
};

TEST(StructuredReader, ReadsEachTypeWithinItsDomain) {
  const Reads f("n: -2.5\np: 3\ni: 7\nb: true\nz: 0\nw: hold\nc: 4\nl: [a, b]\n");
  const StructuredReader rd{f.path};
  EXPECT_EQ(rd.Num(f["n"], "n"), -2.5);
  EXPECT_EQ(rd.Pos(f["p"], "p"), 3.0);
  EXPECT_EQ(rd.Int(f["i"], "i", 0, 10), 7);
  EXPECT_TRUE(rd.Bool(f["b"], "b"));
  EXPECT_FALSE(rd.Bool(f["z"], "z"));
  EXPECT_EQ(rd.OneOf(f["w"], "w", {"hold", "linear"}), "hold");
  EXPECT_EQ(rd.Words(f["l"], "l"), (std::vector<std::string>{"a", "b"}));
  const StructuredReader columns{f.path, true};
  EXPECT_EQ(columns.Str(f["c"], "c"), "4");  // a CSV column by number
  EXPECT_EQ(StructuredReader::Join("", "rate_hz"), "rate_hz");
  EXPECT_EQ(StructuredReader::Join("csv", "period_s"), "csv.period_s");
}

TEST(StructuredReader, NamesTheFileAndTheKeyOfEveryBadValue) {
  const Reads f("s: word\nneg: -1\nfrac: 2.5\nbig: 11\nb: 2\nw: mean\nc: 4\nm: {a: 1, x: 2}\ne: []\n");
  const StructuredReader rd{f.path};
  ExpectInputError([&] { rd.Num(f["s"], "solver.s"); }, Expected{f.path, 0, 0, "solver.s", "expected a number"});
  ExpectInputError([&] { rd.Pos(f["neg"], "neg"); }, Expected{f.path, 0, 0, "neg", "expected a positive number"});
  ExpectInputError([&] { rd.Int(f["frac"], "frac", 0, 10); }, Expected{f.path, 0, 0, "frac", "expected an integer in [0, 10]"});
  ExpectInputError([&] { rd.Int(f["big"], "big", 0, 10); }, Expected{f.path, 0, 0, "big", "expected an integer in [0, 10]"});
  ExpectInputError([&] { rd.Bool(f["b"], "b"); }, Expected{f.path, 0, 0, "b", "expected true or false"});
  ExpectInputError([&] { rd.OneOf(f["w"], "w", {"hold", "linear"}); },
                   Expected{f.path, 0, 0, "w", "'mean' is not one of: hold, linear"});
  ExpectInputError([&] { rd.Str(f["c"], "c"); }, Expected{f.path, 0, 0, "c", "expected a word"});
  ExpectInputError([&] { rd.Keys(f["m"], "m", {"a", "b"}); },
                   Expected{f.path, 0, 0, "m.x", "unknown key (expected one of: a, b)"});
  ExpectInputError([&] { rd.Keys(f["s"], "s", {"a"}); }, Expected{f.path, 0, 0, "s", "expected a map"});
  ExpectInputError([&] { rd.Seq(f["e"], "e"); }, Expected{f.path, 0, 0, "e", "expected a non-empty list"});
  ExpectInputError([&] { rd.Words(f["e"], "e"); }, Expected{f.path, 0, 0, "e", "expected a non-empty list of names"});
}

}  // namespace
}  // namespace wmrid
