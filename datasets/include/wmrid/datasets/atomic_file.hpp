// Outputs are written whole or not at all (DESIGN.md §7): a temporary file in the destination's
// folder, fsync, rename over the destination, fsync of the folder. Outputs go only to regular
// files or new paths, and never onto an input of the same command. Inputs are read only from
// regular files of at most kMaxInputBytes, so a FIFO, a terminal or /dev/zero cannot hang a
// command or fill the memory.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wmrid {

// The largest input file ReadFileBytes reads (1 GiB: a run log of about 10^7 rows).
inline constexpr std::uint64_t kMaxInputBytes = std::uint64_t{1} << 30;

// Throws InputError(path, ...) if the folder is missing or unwritable, if `path` exists and is
// not a regular file (a device such as /dev/full, a FIFO, a folder), or any step fails; the
// temporary file is removed then and the destination is left as it was.
void WriteFileAtomic(const std::string& path, const std::string& content);

// The whole file as bytes. Throws InputError(path, ...) if it cannot be read, is not a regular
// file (checked on the open descriptor, which is opened without blocking, so a FIFO is refused
// rather than waited on) or is larger than kMaxInputBytes.
std::string ReadFileBytes(const std::string& path);

// A path given to a command, with the option that named it ("--log", "--out-dir/AMP_A.csv").
struct NamedPath {
  std::string option;
  std::string path;
};

// Checks a command's destinations before it does any work:
// - every output file is a new path or an existing regular file (after following symlinks);
// - no output file is an input, compared by resolved path (symlinks, "./" and ".." forms) and,
//   for existing files, by device and inode (hard links);
// - no input lies inside an output folder (a folder the command fills with files of its own
//   naming, e.g. compare's plots/);
// - no two outputs are the same file.
// Throws InputError naming the output and, where it applies, the input with their options.
// Inputs that do not name an existing file (a preset name such as SL_1) are ignored.
void CheckOutputsAreNotInputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& output_files,
                              const std::vector<NamedPath>& output_folders = {});

// Creates `folder` if needed and checks a file can be written in it; throws InputError naming the
// folder if not.
void PrepareOutputFolder(const std::string& folder);

}  // namespace wmrid
