#include "wmrid/datasets/atomic_file.hpp"

#include <sys/stat.h>

#include <filesystem>

#include "test_util.hpp"

namespace wmrid {
namespace {

using test::ExpectInputError;
using test::ScratchDir;

TEST(AtomicFile, WritesWholeContentAndReplaces) {
  ScratchDir dir;
  const std::string p = dir.File("out.txt");
  WriteFileAtomic(p, "first\n");
  EXPECT_EQ(test::ReadAll(p), "first\n");
  WriteFileAtomic(p, std::string("second\0x", 8));
  EXPECT_EQ(test::ReadAll(p), std::string("second\0x", 8));
  // Only the destination is left in the folder: no temporary files.
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename(), "out.txt");
    ++n;
  }
  EXPECT_EQ(n, 1);
}

TEST(AtomicFile, MissingFolderLeavesNoFile) {
  ScratchDir dir;
  const std::string p = dir.File("no-such-folder/out.txt");
  ExpectInputError([&] { WriteFileAtomic(p, "x"); }, {p, 0, 0, "", "does not exist"});
  EXPECT_FALSE(std::filesystem::exists(dir.File("no-such-folder")));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(AtomicFile, DestinationIsAFolder) {
  ScratchDir dir;
  const std::string p = dir.File("sub");
  std::filesystem::create_directory(p);
  ExpectInputError([&] { WriteFileAtomic(p, "x"); }, {p, 0, 0, "", "cannot write"});
  // The temporary file is gone again.
  int n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++n;
  EXPECT_EQ(n, 1);
}

TEST(AtomicFile, UnwritableFolder) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  ScratchDir dir;
  ::chmod(dir.path().c_str(), 0500);
  const std::string p = dir.File("out.txt");
  ExpectInputError([&] { WriteFileAtomic(p, "x"); }, {p, 0, 0, "", "cannot write"});
  ::chmod(dir.path().c_str(), 0700);
  EXPECT_FALSE(std::filesystem::exists(p));
}

TEST(AtomicFile, ReadFileBytesMissing) {
  ScratchDir dir;
  const std::string p = dir.File("none.csv");
  ExpectInputError([&] { ReadFileBytes(p); }, {p, 0, 0, "", "cannot read"});
  ExpectInputError([&] { ReadFileBytes(dir.path()); }, {dir.path(), 0, 0, "", "folder"});
}

}  // namespace
}  // namespace wmrid
