#include "wmrid/datasets/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <limits>
#include <random>

#include "test_util.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

using test::ExpectInputError;
using test::ScratchDir;

const char* const kFixture = "tests/data/datasets/bom_crlf.csv";

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(InputError, WhatNamesTheLocation) {
  EXPECT_STREQ(InputError("a.csv", 3, 7, "", "bad").what(), "a.csv:3:7: bad");
  EXPECT_STREQ(InputError("a.csv", 3, 0, "", "bad").what(), "a.csv:3: bad");
  EXPECT_STREQ(InputError("p.yaml", 0, 0, "geometry.wheel_radius_m", "bad").what(),
               "p.yaml: key 'geometry.wheel_radius_m': bad");
  EXPECT_STREQ(InputError("p.yaml", 0, 0, "", "bad").what(), "p.yaml: bad");
  const InputError e("f", 1, 2, "k", "m");
  EXPECT_EQ(e.message, "m");
  EXPECT_EQ(e.key, "k");
}

TEST(Csv, ReadsMetadataHeaderAndRows) {
  ScratchDir dir;
  const std::string p = dir.Write("a.csv",
                                  "# amplifier: AMP_A\n#serial:\n# channel:  left \n"
                                  "dac_V, current_A,branch\n-1.5,2e-3,up\n+3,  -0,down\n");
  CsvReadOptions o;
  o.required = {"dac_V", "current_A"};
  o.text_columns = {"branch"};
  const CsvTable t = ReadCsv(p, o);
  EXPECT_EQ(t.path, p);
  ASSERT_EQ(t.metadata.size(), 3u);
  EXPECT_EQ(t.metadata[0], (std::pair<std::string, std::string>{"amplifier", "AMP_A"}));
  EXPECT_EQ(t.Meta("serial"), "");
  EXPECT_EQ(t.Meta("channel"), "left");
  EXPECT_EQ(t.MetaLine("channel"), 3);
  EXPECT_FALSE(t.Meta("nothing").has_value());
  EXPECT_EQ(t.header, (std::vector<std::string>{"dac_V", "current_A", "branch"}));
  EXPECT_EQ(t.header_line, 4);
  EXPECT_EQ(t.row_line, (std::vector<int>{5, 6}));
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.Column("dac_V"), (std::vector<double>{-1.5, 3}));
  EXPECT_TRUE(std::signbit(t.Column("current_A")[1]));
  EXPECT_EQ(t.TextColumn("branch"), (std::vector<std::string>{"up", "down"}));
  EXPECT_TRUE(t.Has("branch"));
  EXPECT_FALSE(t.Has("pin9_V"));
  ExpectInputError([&] { t.Column("pin9_V"); }, {p, 4, 0, "", "pin9_V"});
  ExpectInputError([&] { t.Column("branch"); }, {p, 4, 0, "", "branch"});
  ExpectInputError([&] { t.TextColumn("dac_V"); }, {p, 4, 0, "", "dac_V"});
}

TEST(Csv, AcceptsBomAndCrlf) {
  const CsvTable t = ReadCsv(kFixture);
  EXPECT_EQ(t.Meta("motor_set"), "Set_A");
  EXPECT_EQ(t.header, (std::vector<std::string>{"voltage_V", "current_A", "wheel_speed_radps"}));
  EXPECT_EQ(t.Column("wheel_speed_radps"), (std::vector<double>{0.5, -1.25}));
  EXPECT_EQ(t.row_line, (std::vector<int>{3, 4}));
}

TEST(Csv, ColumnsAreCountedAfterTheBomInCharacters) {
  ScratchDir dir;
  // "é" is two bytes but one character; the BOM is not a character of the line.
  const std::string p = dir.Write("u.csv", "\xEF\xBB\xBF" "a,b\n1,x\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 2, 3, "", "'b'"});
  const std::string q = dir.Write("v.csv", "# note: caf\xC3\xA9\na,b\n\xC3\xA9,1\n");
  ExpectInputError([&] { ReadCsv(q); }, {q, 3, 1, "", "not a number"});
  const std::string r = dir.Write("w.csv", "a,b\n1,\xC3\xA9\xC3\xA9,2\n");
  ExpectInputError([&] { ReadCsv(r); }, {r, 2, 6, "", "row has 3 cells"});
}

TEST(Csv, EmptyFile) {
  ScratchDir dir;
  for (const std::string content : {"", "\n\n", "\xEF\xBB\xBF", "  \r\n"}) {
    const std::string p = dir.Write("e.csv", content);
    ExpectInputError([&] { ReadCsv(p); }, {p, 0, 0, "", "empty file"});
  }
}

TEST(Csv, MetadataOnlyHasNoHeader) {
  ScratchDir dir;
  const std::string p = dir.Write("m.csv", "# a: 1\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 0, 0, "", "no header row"});
}

TEST(Csv, HeaderOnly) {
  ScratchDir dir;
  const std::string p = dir.Write("h.csv", "# a: 1\nt_s,x\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 2, 0, "", "no data rows"});
  CsvReadOptions o;
  o.min_rows = 0;
  EXPECT_EQ(ReadCsv(p, o).rows(), 0u);
  o.min_rows = 3;
  const std::string q = dir.Write("h2.csv", "t_s\n1\n2\n");
  ExpectInputError([&] { ReadCsv(q, o); }, {q, 1, 0, "", "only 2 data rows"});
}

TEST(Csv, WrongDelimiter) {
  ScratchDir dir;
  const std::string p = dir.Write("s.csv", "t_s;x\n1;2\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 1, 4, "", "wrong delimiter: found ';'"});
  const std::string q = dir.Write("t.csv", "t_s\tx\n1\t2\n");
  ExpectInputError([&] { ReadCsv(q); }, {q, 1, 4, "", "wrong delimiter: found a tab"});
  // A one-column header cannot show it; the rows then do.
  const std::string r = dir.Write("r.csv", "t_s\n1;2\n");
  ExpectInputError([&] { ReadCsv(r); }, {r, 2, 1, "", "wrong delimiter?"});
}

TEST(Csv, DuplicateAndEmptyColumnNames) {
  ScratchDir dir;
  const std::string p = dir.Write("d.csv", "t_s,x,t_s\n1,2,3\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 1, 7, "", "duplicate column 't_s' (also column 1)"});
  const std::string q = dir.Write("e.csv", "t_s,,x\n1,2,3\n");
  ExpectInputError([&] { ReadCsv(q); }, {q, 1, 5, "", "empty column name"});
  const std::string r = dir.Write("q.csv", "\"t_s\",x\n1,2\n");
  ExpectInputError([&] { ReadCsv(r); }, {r, 1, 1, "", "quoted"});
}

TEST(Csv, MissingRequiredColumn) {
  ScratchDir dir;
  const std::string p = dir.Write("r.csv", "# k: v\nt_s,x\n1,2\n");
  CsvReadOptions o;
  o.required = {"t_s", "current_left_A"};
  ExpectInputError([&] { ReadCsv(p, o); }, {p, 2, 0, "", "missing required column 'current_left_A'"});
}

TEST(Csv, WrongCellCount) {
  ScratchDir dir;
  const std::string p = dir.Write("few.csv", "a,b,c\n1,2,3\n4,5\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 3, 4, "", "row has 2 cells but the header has 3"});
  const std::string q = dir.Write("many.csv", "a,b\n1,2\n3,4,55\n");
  ExpectInputError([&] { ReadCsv(q); }, {q, 3, 5, "", "row has 3 cells but the header has 2"});
  const std::string r = dir.Write("trail.csv", "a,b\n1,2,\n");
  ExpectInputError([&] { ReadCsv(r); }, {r, 2, 5, "", "row has 3 cells"});
}

TEST(Csv, NonNumericCellNamesLineColumnAndHeader) {
  ScratchDir dir;
  const std::string p = dir.Write("n.csv", "# a: 1\nt_s,current_A\n0,1\n0.1,  1.2x\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 4, 7, "", "not a number: '1.2x' in column 'current_A'"});
  for (const std::string cell : {"0x10", "1,5e", "--1", "+-1", "+", "1 2", "1.2.3"}) {
    const std::string q = dir.Write("n2.csv", "a,b\n1," + cell + "\n");
    EXPECT_THROW(ReadCsv(q), InputError) << cell;
  }
}

TEST(Csv, NonFiniteAndEmptyCells) {
  ScratchDir dir;
  for (const std::string cell : {"nan", "NaN", "inf", "-inf", "Infinity"}) {
    const std::string p = dir.Write("f.csv", "a,b\n1," + cell + "\n");
    ExpectInputError([&] { ReadCsv(p); }, {p, 2, 3, "", "non-finite value '" + cell + "' in column 'b'"});
  }
  const std::string big = dir.Write("big.csv", "a,b\n1e999,1\n");
  ExpectInputError([&] { ReadCsv(big); }, {big, 2, 1, "", "out of range in column 'a'"});
  const std::string e = dir.Write("e.csv", "a,b\n1,2\n3,  \n");
  ExpectInputError([&] { ReadCsv(e); }, {e, 3, 5, "", "empty cell in column 'b'"});
  CsvReadOptions o;
  o.text_columns = {"b"};
  const std::string t = dir.Write("t.csv", "a,b\n1,\n");
  ExpectInputError([&] { ReadCsv(t, o); }, {t, 2, 3, "", "empty cell in column 'b'"});
}

TEST(Csv, BlankLinesAndStrayCarriageReturns) {
  ScratchDir dir;
  const std::string p = dir.Write("b.csv", "a\n1\n\n2\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 3, 0, "", "blank line"});
  // Trailing blank lines are only the end of the file.
  EXPECT_EQ(ReadCsv(dir.Write("c.csv", "a\n1\n\n\n")).rows(), 1u);
  const std::string q = dir.Write("cr.csv", "a,b\r1,2\r");
  ExpectInputError([&] { ReadCsv(q); }, {q, 1, 4, "", "carriage return"});
}

TEST(Csv, MalformedMetadata) {
  ScratchDir dir;
  const std::string p = dir.Write("m.csv", "# format wmrid-run-log 1\nt_s\n1\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 1, 9, "", "malformed metadata line"});
  const std::string q = dir.Write("m2.csv", "# ok: 1\n#: value\nt_s\n1\n");
  ExpectInputError([&] { ReadCsv(q); }, {q, 2, 2, "", "malformed metadata line"});
  const std::string r = dir.Write("m3.csv", "#\nt_s\n1\n");
  ExpectInputError([&] { ReadCsv(r); }, {r, 1, 2, "", "malformed metadata line"});
  const std::string s = dir.Write("m4.csv", "# a: 1\n# a: 2\nt_s\n1\n");
  ExpectInputError([&] { ReadCsv(s); }, {s, 2, 3, "", "duplicate metadata key 'a' (first on line 1)"});
  // A comment after the header is a data row that is not a number.
  const std::string u = dir.Write("m5.csv", "t_s\n# a: 1\n");
  ExpectInputError([&] { ReadCsv(u); }, {u, 2, 1, "", "not a number"});
}

TEST(Csv, InvalidUtf8) {
  ScratchDir dir;
  const std::string p = dir.Write("u.csv", "a,b\n1,\xFF\n");
  ExpectInputError([&] { ReadCsv(p); }, {p, 2, 3, "", "invalid UTF-8"});
}

TEST(Csv, MissingFile) {
  ExpectInputError([] { ReadCsv("tests/data/datasets/no-such-file.csv"); },
                   {"tests/data/datasets/no-such-file.csv", 0, 0, "", "cannot read"});
}

TEST(Csv, RoundTripIsBitExact) {
  std::mt19937_64 rng(7);
  std::vector<std::vector<double>> columns(3);
  const double special[] = {0.0, -0.0, 0.1, 1.0 / 3, 5e-324, 2.2250738585072014e-308,
                            std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                            123456789012.0, 1e21, 1e-7};
  for (double v : special) columns[0].push_back(v);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> e(-300, 300);
  for (std::size_t i = 0; i < columns[0].size() * 2; ++i) {
    columns[i % 2 + 1].push_back(std::ldexp(u(rng), e(rng)));
  }
  columns[0].resize(columns[1].size(), 42.0);
  const std::vector<std::string> header = {"a", "b_V", "c"};
  const std::vector<std::pair<std::string, std::string>> meta = {{"format", "x 1"}, {"empty", ""}};
  const std::string text = FormatCsv(meta, header, columns);
  const CsvTable t = ParseCsv("mem.csv", text);
  EXPECT_EQ(t.metadata, meta);
  EXPECT_EQ(t.header, header);
  for (std::size_t c = 0; c < header.size(); ++c) {
    const auto& got = t.Column(header[c]);
    ASSERT_EQ(got.size(), columns[c].size());
    for (std::size_t r = 0; r < got.size(); ++r) EXPECT_TRUE(SameBits(got[r], columns[c][r])) << got[r];
  }
  EXPECT_EQ(FormatCsv(t), text);
}

TEST(Csv, RoundTripWithTextColumns) {
  CsvTable t;
  t.metadata = {{"amplifier", "AMP_A"}};
  t.header = {"dac_V", "branch", "current_A"};
  t.numbers["dac_V"] = {-10, 0.1};
  t.numbers["current_A"] = {-25.000000000000004, 3};
  t.texts["branch"] = {"up", "down"};
  const std::string text = FormatCsv(t);
  CsvReadOptions o;
  o.text_columns = {"branch"};
  const CsvTable back = ParseCsv("mem.csv", text, o);
  EXPECT_EQ(back.numbers, t.numbers);
  EXPECT_EQ(back.texts, t.texts);
  EXPECT_EQ(FormatCsv(back), text);
}

TEST(Csv, FormatRejectsWhatWouldNotReadBack) {
  const std::vector<std::string> h = {"a"};
  EXPECT_THROW(FormatCsv({}, h, {{std::nan("")}}), std::invalid_argument);
  EXPECT_THROW(FormatCsv({}, h, {{1.0}, {2.0}}), std::invalid_argument);
  EXPECT_THROW(FormatCsv({}, {"a", "b"}, {{1.0}, {2.0, 3.0}}), std::invalid_argument);
  EXPECT_THROW(FormatCsv({}, {"a", "a"}, {{1.0}, {2.0}}), std::invalid_argument);
  EXPECT_THROW(FormatCsv({}, {"a;b"}, {{1.0}}), std::invalid_argument);
  EXPECT_THROW(FormatCsv({{"k:x", "v"}}, h, {{1.0}}), std::invalid_argument);
  EXPECT_THROW(FormatCsv({{"k", "v\n"}}, h, {{1.0}}), std::invalid_argument);
  EXPECT_THROW(FormatCsv({}, {}, {}), std::invalid_argument);
}

TEST(Csv, ParseNumber) {
  double v = 0;
  EXPECT_TRUE(ParseNumber(" 1.5e3 ", &v));
  EXPECT_EQ(v, 1500);
  EXPECT_TRUE(ParseNumber("+.5", &v));
  EXPECT_EQ(v, 0.5);
  EXPECT_FALSE(ParseNumber("nan", &v));
  EXPECT_FALSE(ParseNumber("", &v));
  EXPECT_FALSE(ParseNumber("1e999", &v));
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_THROW(FormatNumber(INFINITY), std::invalid_argument);
}


// The rows' fast number path (fast_float) against std::from_chars, the reference every message
// and every round trip was written for: the same bits for every accepted cell, the same refusal
// (and message) for every other one.
TEST(Csv, CellNumbersMatchFromChars) {
  std::mt19937_64 rng(11);
  std::vector<std::string> cells = {"0", "-0", "+0", "0.0", "1", "-1", "+7.25", "1e-300", "4.9e-324",
                                    "2.2250738585072014e-308", "2.225073858507201e-308", "1.7976931348623157e308",
                                    ".5", "5.", "-.5", "1E5", "1e+05", "00012", "123456789012345678901234567890"};
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> exponent(-320, 300);
  for (int k = 0; k < 2000; ++k) {
    const double v = unit(rng) * std::pow(10.0, exponent(rng));
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    cells.emplace_back(buf, r.ptr);
  }
  std::string csv = "x\n";
  for (const auto& c : cells) csv += c + "\n";
  const CsvTable t = ParseCsv("cells.csv", csv);
  const auto& x = t.Column("x");
  ASSERT_EQ(x.size(), cells.size());
  for (std::size_t k = 0; k < cells.size(); ++k) {
    std::string_view text = cells[k];
    if (text.front() == '+') text.remove_prefix(1);
    double ref = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), ref);
    if (r.ec == std::errc::result_out_of_range) continue;  // refused below, separately
    ASSERT_EQ(r.ec, std::errc()) << cells[k];
    EXPECT_TRUE(SameBits(x[k], ref)) << cells[k];
  }
  for (const char* bad : {"1e-400", "1e999", "-1e999", "inf", "-inf", "nan", "+-1", "++1", "--1", "1e", "0x10", "1,5"}) {
    const std::string one = std::string("a,b\n1,") + bad + "\n";
    EXPECT_THROW(ParseCsv("bad.csv", one), InputError) << bad;
  }
  ExpectInputError([] { ParseCsv("bad.csv", "a,b\n1,2\n3,1e-400\n"); }, {"bad.csv", 3, 3, "", "out of range in column 'b'"});
  ExpectInputError([] { ParseCsv("bad.csv", "a,b\n1,2\n3,-inf\n"); }, {"bad.csv", 3, 3, "", "non-finite value '-inf'"});
  ExpectInputError([] { ParseCsv("bad.csv", "a,b\n1,2\n3, +-4\n"); }, {"bad.csv", 3, 4, "", "not a number: '+-4'"});
  ExpectInputError([] { ParseCsv("bad.csv", "a,b\n1,2\n3,4,5\n"); }, {"bad.csv", 3, 5, "", "row has 3 cells"});
  ExpectInputError([] { ParseCsv("bad.csv", "a,b\n1,2\n3\n"); }, {"bad.csv", 3, 2, "", "row has 1 cells"});
  ExpectInputError([] { ParseCsv("bad.csv", "a,b\n1,2\n3, \n"); }, {"bad.csv", 3, 4, "", "empty cell in column 'b'"});
}

}  // namespace
}  // namespace wmrid
