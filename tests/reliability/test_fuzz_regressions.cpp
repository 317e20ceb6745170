// Replays every seed (fuzz/corpus/<target>/) and every input a fuzzer once failed on
// (fuzz/regressions/<target>/) through the same "one input" functions the libFuzzer targets use
// (fuzz/fuzz_inputs.cpp), so the normal build keeps them fixed without clang or libFuzzer.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_inputs.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::set<std::string> TargetNames() {
  std::set<std::string> names;
  for (const auto& t : fuzz::Targets()) names.insert(t.name);
  return names;
}

// A folder under corpus/ or regressions/ that names no target would silently never run.
TEST(FuzzRegressions, EveryFolderNamesATarget) {
  const std::set<std::string> names = TargetNames();
  for (const char* root : {"fuzz/corpus", "fuzz/regressions"}) {
    ASSERT_TRUE(fs::is_directory(root)) << root << " (tests run from the project root)";
    for (const auto& e : fs::directory_iterator(root)) {
      if (e.is_directory()) {
        EXPECT_TRUE(names.count(e.path().filename().string())) << e.path();
      }
    }
  }
}

TEST(FuzzRegressions, EveryTargetHasSeeds) {
  for (const auto& t : fuzz::Targets()) {
    EXPECT_FALSE(FilesIn(fs::path("fuzz/corpus") / t.name).empty()) << "no seeds for " << t.name;
  }
}

class Replay : public ::testing::TestWithParam<std::string> {};

TEST_P(Replay, SeedsAndRegressions) {
  const fuzz::Target* target = fuzz::FindTarget(GetParam());
  ASSERT_NE(target, nullptr);
  int n = 0;
  for (const char* root : {"fuzz/corpus", "fuzz/regressions"}) {
    for (const fs::path& f : FilesIn(fs::path(root) / target->name)) {
      const std::string failure = fuzz::RunOne(*target, ReadAll(f));
      EXPECT_EQ(failure, "") << f;
      ++n;
    }
  }
  EXPECT_GT(n, 0);
}

std::vector<std::string> AllTargets() {
  std::vector<std::string> v;
  for (const auto& t : fuzz::Targets()) v.emplace_back(t.name);
  return v;
}

INSTANTIATE_TEST_SUITE_P(Fuzz, Replay, ::testing::ValuesIn(AllTargets()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
}  // namespace wmrid
