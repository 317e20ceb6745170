// The bad-input corpus (tests/data/bad/): every file in MANIFEST.csv goes through the
// wmrid command that reads its format and must give exit status 2, a message on stderr that names
// the file and the line (file:line[:column]) or the key, and no output file (not even a temporary
// one) afterwards. Formats whose command does not exist yet are run through their public reader
// ("reader:<name>") with the same checks on the InputError; switching such a row to the command
// is a one-line edit of the manifest.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "wmrid/control/trajectory.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDir = "tests/data/bad";
constexpr const char* kManifest = "tests/data/bad/MANIFEST.csv";

struct Case {
  std::string file;     // relative to the project root
  std::string command;  // wmrid arguments with {file}, {out} and {dir}, or reader:<name>
  std::string where;    // line | key | file: what the message must locate besides the file
  std::string expect;   // substring of the message
  int manifest_line = 0;
};

// MANIFEST.csv: '#' comments, a header "file,command,where,expect", then one case a line; the
// last field is the rest of the line, so it may contain commas.
std::vector<Case> LoadManifest() {
  std::vector<Case> cases;
  std::ifstream in(kManifest);
  std::string line;
  int n = 0;
  bool header = true;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    Case c;
    c.manifest_line = n;
    std::size_t a = line.find(','), b = line.find(',', a + 1), d = line.find(',', b + 1);
    if (a == std::string::npos || b == std::string::npos || d == std::string::npos) {
      c.file = "<malformed manifest line " + std::to_string(n) + ">";
    } else {
      c.file = std::string(kDir) + "/" + line.substr(0, a);
      c.command = line.substr(a + 1, b - a - 1);
      c.where = line.substr(b + 1, d - b - 1);
      c.expect = line.substr(d + 1);
    }
    cases.push_back(c);
  }
  return cases;
}

std::string Replace(std::string s, const std::string& what, const std::string& with) {
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + with.size())) s.replace(p, what.size(), with);
  return s;
}

std::string Escape(const std::string& s) { return std::regex_replace(s, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)"); }

// The message names the file, and the line or the key as the case says.
void ExpectLocated(const Case& c, const std::string& message) {
  EXPECT_NE(message.find(c.file), std::string::npos) << "does not name the file: " << message;
  EXPECT_NE(message.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << message;
  if (c.where == "line") {
    EXPECT_TRUE(std::regex_search(message, std::regex(Escape(c.file) + ":[0-9]+"))) << "no file:line in: " << message;
  } else if (c.where == "key") {
    EXPECT_NE(message.find("key '"), std::string::npos) << "no key in: " << message;
  } else {
    EXPECT_EQ(c.where, "file") << "manifest line " << c.manifest_line << ": where must be line, key or file";
  }
}

void RunReader(const Case& c) {
  const std::string reader = c.command.substr(7);
  try {
    if (reader == "run_log") {
      ReadRunLog(c.file);
    } else if (reader == "trajectory_spec") {
      ReadTrajectorySpec(c.file);
    } else if (reader == "robot_description") {
      ReadRobotDescription(c.file);
    } else {
      FAIL() << "manifest line " << c.manifest_line << ": unknown reader '" << reader << "'";
    }
    ADD_FAILURE() << c.file << " was accepted by " << reader;
  } catch (const InputError& e) {
    ExpectLocated(c, e.what());
  }
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, ExitTwoNamedAndNoOutput) {
  const Case& c = GetParam();
  ASSERT_FALSE(c.command.empty()) << c.file;
  ASSERT_TRUE(fs::is_regular_file(c.file)) << c.file;
  if (c.command.rfind("reader:", 0) == 0) return RunReader(c);
  const fs::path dir = test::ScratchDir("bad_" + fs::path(c.file).filename().string());
  const std::string out = (dir / "out.csv").string();
  const std::string args = Replace(Replace(c.command, "{file}", c.file), "{out}", out);
  const auto r = test::RunWmrid(Replace(args, "{dir}", dir.string()));
  EXPECT_EQ(r.status, 2) << c.file << "\n" << r.err;
  ExpectLocated(c, r.err);
  EXPECT_TRUE(fs::is_empty(dir)) << "output left behind for " << c.file;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
}

std::string CaseName(const ::testing::TestParamInfo<Case>& i) {
  std::string s = fs::path(i.param.file).filename().string();
  for (char& ch : s) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return s;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(LoadManifest()), CaseName);

// Every file in the folder is in the manifest, and the corpus holds at least 168 cases.
TEST(BadInputCorpus, ManifestCoversTheFolder) {
  std::map<std::string, int> listed;
  for (const Case& c : LoadManifest()) ++listed[c.file];
  EXPECT_GE(listed.size(), 168u);  // 118 cases after the first round, and at least 50 more since
  for (const auto& [f, n] : listed) EXPECT_EQ(n, 1) << f << " listed more than once";
  for (const auto& e : fs::recursive_directory_iterator(kDir)) {
    if (!e.is_regular_file()) continue;
    const std::string p = e.path().string();
    if (p == kManifest || p.find("/ok/") != std::string::npos || e.path().filename() == "README.md") continue;
    EXPECT_TRUE(listed.count(p)) << p << " is not in " << kManifest;
  }
}

}  // namespace
}  // namespace wmrid
