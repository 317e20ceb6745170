// `wmrid identify` against the goldens of tests/data/golden/identify/ (made by make.sh there, one
// case per "# case" line of cases.txt): the --json stdout, the text report, the written parameter
// file and, with --report, the report's JSON, text and file names. Numbers (estimates, sigma and
// every other figure) agree to 1e-9 relative, everything else is identical; wall times (the
// solver's time_s, the output error's timings in its remark) are skipped.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/json.hpp"
#include "wmrid/identification/pipeline.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;
using test::ScratchDir;
using test::Slurp;

constexpr const char* kGolden = "tests/data/golden/identify";
constexpr double kRelative = 1e-9;

struct Case {
  std::string name, args;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> Cases() {
  std::vector<Case> cases;
  std::ifstream f(std::string(kGolden) + "/cases.txt");
  std::string line;
  const std::string tag = "# case ";
  while (std::getline(f, line)) {
    if (line.rfind(tag, 0) != 0) continue;
    const auto bar = line.find('|');
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(' '));
      s.erase(s.find_last_not_of(' ') + 1);
      return s;
    };
    cases.push_back({trim(line.substr(tag.size(), bar - tag.size())), trim(line.substr(bar + 1))});
  }
  return cases;
}

std::string ReplaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

bool NumbersAgree(double a, double b) {
  if (a == b) return true;
  return std::abs(a - b) <= kRelative * std::max(std::abs(a), std::abs(b));
}

// Compares two texts piece by piece: numbers to kRelative, the text between them exactly.
// Returns "" or the first difference.
std::string CompareText(const std::string& want, const std::string& got) {
  static const std::regex number(R"([-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)");
  auto split = [](const std::string& s) {
    std::vector<std::string> parts;
    std::size_t last = 0;
    for (auto it = std::sregex_iterator(s.begin(), s.end(), number); it != std::sregex_iterator(); ++it) {
      parts.push_back(s.substr(last, static_cast<std::size_t>(it->position()) - last));
      parts.push_back(it->str());
      last = static_cast<std::size_t>(it->position() + it->length());
    }
    parts.push_back(s.substr(last));
    return parts;
  };
  const auto w = split(want), g = split(got);
  for (std::size_t i = 0; i < std::min(w.size(), g.size()); ++i) {
    const bool is_number = i % 2 == 1;
    if (is_number ? NumbersAgree(std::stod(w[i]), std::stod(g[i])) : w[i] == g[i]) continue;
    std::string context;
    for (std::size_t k = i >= 4 ? i - 4 : 0; k <= i; ++k) context += w[k];
    return "after '" + context + "': golden '" + w[i] + "', got '" + g[i] + "'";
  }
  if (w.size() != g.size()) return "the texts have different lengths";
  return "";
}

// Wall times, the figures that are not reproducible: the solver line's and, in the output error's
// remark, each solve's ("N iterations T s") and the "; solve ... s" timings to the end of the line.
std::string MaskTimes(const std::string& text) {
  static const std::regex solver(R"((\nsolver: [^\n]*, )[-+0-9.eE]+( s\n))");
  static const std::regex solves(R"(( iterations )[-+0-9.eE]+( s))");
  static const std::regex solve(R"(; solve [0-9][^\n"]*)");
  std::string t = std::regex_replace(text, solver, "$1<time>$2");
  t = std::regex_replace(t, solves, "$1<time>$2");
  return std::regex_replace(t, solve, "; solve <times>");
}

void CompareJson(const nlohmann::json& want, const nlohmann::json& got, const std::string& where,
                 std::vector<std::string>* diffs) {
  if (where == "solver.time_s" || where == "start.solver.time_s") return;
  if (want.is_number() && got.is_number()) {
    if (!NumbersAgree(want.get<double>(), got.get<double>()))
      diffs->push_back(where + ": golden " + want.dump() + ", got " + got.dump());
    return;
  }
  if (want.type() != got.type()) {
    diffs->push_back(where + ": golden " + want.dump() + ", got " + got.dump());
    return;
  }
  if (want.is_object()) {
    for (auto it = want.begin(); it != want.end(); ++it) {
      const std::string w = where.empty() ? it.key() : where + "." + it.key();
      if (!got.contains(it.key())) diffs->push_back(w + ": missing");
      else CompareJson(*it, got[it.key()], w, diffs);
    }
    for (auto it = got.begin(); it != got.end(); ++it)
      if (!want.contains(it.key())) diffs->push_back((where.empty() ? "" : where + ".") + it.key() + ": not in the golden");
    return;
  }
  if (want.is_array()) {
    if (want.size() != got.size()) {
      diffs->push_back(where + ": " + std::to_string(want.size()) + " elements in the golden, " +
                       std::to_string(got.size()) + " now");
      return;
    }
    for (std::size_t i = 0; i < want.size(); ++i) CompareJson(want[i], got[i], where + "[" + std::to_string(i) + "]", diffs);
    return;
  }
  if (want.is_string()) {
    if (MaskTimes(want.get<std::string>()) != MaskTimes(got.get<std::string>()))
      diffs->push_back(where + ": golden " + want.dump() + ", got " + got.dump());
    return;
  }
  if (want != got) diffs->push_back(where + ": golden " + want.dump() + ", got " + got.dump());
}

void ExpectJson(const std::string& golden_path, const std::string& got_text) {
  const std::string want_text = Slurp(golden_path);
  ASSERT_FALSE(want_text.empty()) << golden_path << " is missing";
  nlohmann::json want, got;
  ASSERT_NO_THROW(want = nlohmann::json::parse(want_text)) << golden_path;
  ASSERT_NO_THROW(got = nlohmann::json::parse(got_text)) << got_text;
  std::vector<std::string> diffs;
  CompareJson(want, got, "", &diffs);
  std::string all;
  for (const auto& d : diffs) all += "  " + d + "\n";
  EXPECT_TRUE(diffs.empty()) << golden_path << ":\n" << all;
}

void ExpectText(const std::string& golden_path, const std::string& got) {
  const std::string want = Slurp(golden_path);
  ASSERT_FALSE(want.empty()) << golden_path << " is missing";
  const std::string diff = CompareText(MaskTimes(want), MaskTimes(got));
  EXPECT_EQ(diff, "") << golden_path;
}

class IdentifyGolden : public ::testing::TestWithParam<Case> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(ScratchDir("identify_golden"));
    const auto r = RunWmrid("calibrate all --dir datasets/concic3/calibration --out " + (*dir_ / "cal.yaml").string());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path* dir_;
};
fs::path* IdentifyGolden::dir_ = nullptr;

TEST_P(IdentifyGolden, MatchesTheGolden) {
  const Case c = GetParam();
  const std::string w = dir_->string();
  std::string args = ReplaceAll(ReplaceAll(c.args, "@RUNS@", "datasets/concic3/runs"), "@W@", w);
  const std::string out = w + "/" + c.name + ".yaml";
  const auto r = RunWmrid("identify --params datasets/concic3/nominal.yaml --calibration " + w + "/cal.yaml --json " +
                          args + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string g = std::string(kGolden) + "/" + c.name;
  ExpectJson(g + ".json", ReplaceAll(r.out, w, "@W@"));
  ExpectText(g + ".txt", ReplaceAll(r.err, w, "@W@"));
  ExpectText(g + ".yaml", ReplaceAll(Slurp(out), w, "@W@"));
  const fs::path report = fs::path(w) / (c.name + ".report");
  EXPECT_EQ(fs::exists(report), fs::exists(g + ".files")) << report;
  if (fs::exists(g + ".files")) {
    ExpectJson(g + ".report.json", ReplaceAll(Slurp((report / "identification.json").string()), w, "@W@"));
    ExpectText(g + ".report.txt", ReplaceAll(Slurp((report / "identification.txt").string()), w, "@W@"));
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(report)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    std::string listing;
    for (const auto& n : names) listing += n + "\n";
    EXPECT_EQ(listing, Slurp(g + ".files"));
  }
}

// Without --validate (or --report) nothing is simulated: the JSON says "validation": "not run" and
// no run has fit_percent; everything else is the golden's.
TEST_F(IdentifyGolden, WithoutValidateTheFitsAreLeftOut) {
  const std::string w = dir_->string();
  const auto r = RunWmrid("identify --params datasets/concic3/nominal.yaml --calibration " + w +
                          "/cal.yaml --json --log-dir datasets/concic3/runs --out " + w + "/equation_error.yaml");
  ASSERT_EQ(r.status, 0) << r.err;
  nlohmann::json got = nlohmann::json::parse(r.out);
  EXPECT_EQ(got.value("validation", ""), "not run");
  nlohmann::json want = nlohmann::json::parse(Slurp(std::string(kGolden) + "/equation_error.json"));
  for (auto& [name, run] : want["fit"].items()) {
    EXPECT_FALSE(got["fit"][name].contains("fit_percent")) << name;
    run.erase("fit_percent");
  }
  got.erase("validation");
  std::vector<std::string> diffs;
  CompareJson(want, nlohmann::json::parse(ReplaceAll(got.dump(), w, "@W@")), "", &diffs);
  EXPECT_TRUE(diffs.empty()) << diffs.size() << " differences, first: " << (diffs.empty() ? "" : diffs[0]);
  EXPECT_NE(r.err.find("validation: not run"), std::string::npos) << r.err;
}

// The library entry point called in-process, as a program of one's own would: the same result as
// the command line (its JSON less the parameter file's path), and the text report from the struct.
TEST_F(IdentifyGolden, TheLibraryCallGivesTheCommandLinesResult) {
  const std::string w = dir_->string();
  id::IdentifyRequest rq;
  rq.reference = ReadParams("datasets/concic3/nominal.yaml");
  ApplyParamOverlay(w + "/cal.yaml", rq.reference);
  rq.calibration = id::ReadCalibrationCovariance(w + "/cal.yaml");
  rq.config = id::DefaultConfig();
  rq.validate = true;
  for (const char* run : {"SL_2_FF", "LC_2_FF", "swing_release"})
    rq.runs.push_back({run, ReadRunLog(std::string("datasets/concic3/runs/") + run + ".csv")});
  const id::IdentifyResult result = id::Identify(rq);
  nlohmann::json library = nlohmann::json::parse(id::ToJson(result).dump());
  nlohmann::json cli = nlohmann::json::parse(Slurp(std::string(kGolden) + "/report.json"));
  cli.erase("out");
  std::vector<std::string> diffs;
  CompareJson(cli, library, "", &diffs);
  std::string all;
  for (const auto& d : diffs) all += "  " + d + "\n";
  EXPECT_TRUE(diffs.empty()) << all;
  EXPECT_NE(id::TextReport(result).find("equation error over 3 run(s)"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Shipped, IdentifyGolden, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace wmrid
