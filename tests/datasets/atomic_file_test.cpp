#include "wmrid/datasets/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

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

// A FIFO with no writer would block open() or read() forever: it is refused at once.
TEST(AtomicFile, ReadFileBytesRefusesAFifo) {
  ScratchDir dir;
  const std::string p = dir.File("pipe.csv");
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  ExpectInputError([&] { ReadFileBytes(p); }, {p, 0, 0, "", "a FIFO"});
}

// Character devices never end (/dev/zero) or are not files at all: refused before any byte.
TEST(AtomicFile, ReadFileBytesRefusesDevices) {
  for (const std::string p : {"/dev/zero", "/dev/urandom", "/dev/null"}) {
    if (!std::filesystem::exists(p)) continue;
    ExpectInputError([&] { ReadFileBytes(p); }, {p, 0, 0, "", "a character device"});
  }
}

TEST(AtomicFile, ReadFileBytesFollowsSymlinksToRegularFiles) {
  ScratchDir dir;
  const std::string target = dir.Write("data.csv", "a,b\n1,2\n");
  const std::string link = dir.File("link.csv");
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  EXPECT_EQ(ReadFileBytes(link), "a,b\n1,2\n");
}

// rename() would replace /dev/full by a regular file: an output must be a regular file or new.
TEST(AtomicFile, WriteRefusesADeviceNode) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  ExpectInputError([&] { WriteFileAtomic("/dev/full", "x"); }, {"/dev/full", 0, 0, "", "a character device"});
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/full"));
  ExpectInputError([&] { CheckOutputsAreNotInputs({}, {{"--out", "/dev/full"}}); },
                   {"/dev/full", 0, 0, "", "--out /dev/full is a character device"});
}

TEST(AtomicFile, WriteRefusesAFifo) {
  ScratchDir dir;
  const std::string p = dir.File("pipe.csv");
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  ExpectInputError([&] { WriteFileAtomic(p, "x"); }, {p, 0, 0, "", "a FIFO"});
  EXPECT_TRUE(std::filesystem::is_fifo(p));
}

// The same file reached by another spelling, a symlink (to the file or to its folder) or a hard
// link is the same file.
TEST(AtomicFile, OutputThatIsAnInputIsRefused) {
  ScratchDir dir;
  const std::string in = dir.Write("in.csv", "x\n");
  std::filesystem::create_directory(dir.File("sub"));
  const std::string link = dir.File("link.csv"), hard = dir.File("hard.csv"), dlink = dir.File("dlink");
  ASSERT_EQ(::symlink(in.c_str(), link.c_str()), 0);
  ASSERT_EQ(::link(in.c_str(), hard.c_str()), 0);
  ASSERT_EQ(::symlink(dir.path().c_str(), dlink.c_str()), 0);
  for (const std::string& out : {in, dir.path() + "/./in.csv", dir.path() + "/sub/../in.csv", link, hard,
                                dlink + "/in.csv"}) {
    ExpectInputError([&] { CheckOutputsAreNotInputs({{"--params", in}}, {{"--log", out}}); },
                     {out, 0, 0, "", "--log " + out + " is the same file as the input --params " + in});
  }
  // A relative spelling from the working directory.
  const std::string cwd = std::filesystem::current_path().string();
  std::filesystem::current_path(dir.path());
  EXPECT_THROW(CheckOutputsAreNotInputs({{"--params", "in.csv"}}, {{"--log", "./in.csv"}}), InputError);
  EXPECT_THROW(CheckOutputsAreNotInputs({{"--params", in}}, {{"--log", "in.csv"}}), InputError);
  std::filesystem::current_path(cwd);
  // Different files, a new path and a preset name that is no file pass.
  EXPECT_NO_THROW(CheckOutputsAreNotInputs({{"--params", in}, {"--trajectory", "SL_1"}},
                                           {{"--log", dir.File("new.csv")}, {"--ff-table", dir.File("ff.csv")}}));
  EXPECT_NO_THROW(CheckOutputsAreNotInputs({{"--params", in}}, {{"--log", in + ".out"}}));
}

TEST(AtomicFile, TwoOutputsOnOnePathAreRefused) {
  ScratchDir dir;
  const std::string p = dir.File("run.csv");
  ExpectInputError([&] { CheckOutputsAreNotInputs({}, {{"--log", p}, {"--ff-table", dir.path() + "/./run.csv"}}); },
                   {dir.path() + "/./run.csv", 0, 0, "", "is the same file as the output --log " + p});
}

TEST(AtomicFile, InputInsideAnOutputFolderIsRefused) {
  ScratchDir dir;
  std::filesystem::create_directories(dir.File("out/plots"));
  const std::string in = dir.Write("out/plots/truth.yaml", "x\n");
  const std::string beside = dir.Write("out/plotsx.yaml", "x\n");
  ExpectInputError([&] { CheckOutputsAreNotInputs({{"--plant", in}}, {}, {{"--out", dir.File("out/plots")}}); },
                   {dir.File("out/plots"), 0, 0, "", "the input --plant " + in + " lies inside the output folder"});
  EXPECT_NO_THROW(CheckOutputsAreNotInputs({{"--plant", beside}}, {}, {{"--out", dir.File("out/plots")}}));
  EXPECT_NO_THROW(CheckOutputsAreNotInputs({{"--plant", beside}}, {}, {{"--out", dir.File("out/plots/")}}));
}

}  // namespace
}  // namespace wmrid
