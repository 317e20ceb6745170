#include "wmrid/datasets/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

std::string Folder(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string BaseName(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool WriteAll(int fd, const std::string& content) {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

// "a FIFO", "a character device", ... for messages about what a path is.
const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

namespace fs = std::filesystem;

// The path with symlinks, "." and ".." resolved as far as it exists, the rest normalised.
fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path abs = fs::absolute(path, ec);
  if (ec) abs = fs::path(path);
  const fs::path r = fs::weakly_canonical(abs, ec);
  return ec ? abs.lexically_normal() : r;
}

bool SameFile(const std::string& a, const std::string& b) {
  if (Resolved(a) == Resolved(b)) return true;
  struct stat sa {}, sb {};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

bool Inside(const fs::path& file, const fs::path& folder) {
  auto f = file.begin();
  for (auto d = folder.begin(); d != folder.end(); ++d, ++f) {
    if (d->empty()) continue;  // a trailing separator
    if (f == file.end() || *f != *d) return false;
  }
  return f != file.end();
}

std::string Shown(const NamedPath& p) { return p.option.empty() ? p.path : p.option + " " + p.path; }

}  // namespace

void CheckOutputsAreNotInputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& output_files,
                              const std::vector<NamedPath>& output_folders) {
  for (const NamedPath& out : output_files) {
    struct stat st {};
    if (::stat(out.path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
      throw InputError(out.path, 0, 0, "",
                       Shown(out) + " is " + KindOf(st.st_mode) +
                           ": wmrid writes its outputs only to regular files or new paths");
    }
  }
  std::vector<NamedPath> existing;
  for (const NamedPath& in : inputs) {
    struct stat st {};
    if (!in.path.empty() && ::stat(in.path.c_str(), &st) == 0) existing.push_back(in);
  }
  for (const NamedPath& out : output_files) {
    for (const NamedPath& in : existing) {
      if (SameFile(out.path, in.path)) {
        throw InputError(out.path, 0, 0, "",
                         Shown(out) + " is the same file as the input " + Shown(in) +
                             ": an output must not overwrite an input");
      }
    }
  }
  for (const NamedPath& folder : output_folders) {
    const fs::path f = Resolved(folder.path);
    for (const NamedPath& in : existing) {
      if (Inside(Resolved(in.path), f)) {
        throw InputError(folder.path, 0, 0, "",
                         "the input " + Shown(in) + " lies inside the output folder " + Shown(folder) +
                             ", which the command fills: move the input or choose another folder");
      }
    }
  }
  for (std::size_t i = 0; i < output_files.size(); ++i) {
    for (std::size_t k = i + 1; k < output_files.size(); ++k) {
      if (SameFile(output_files[i].path, output_files[k].path)) {
        throw InputError(output_files[k].path, 0, 0, "",
                         Shown(output_files[k]) + " is the same file as the output " + Shown(output_files[i]) +
                             ": each output needs its own path");
      }
    }
  }
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  if (path.empty() || path.back() == '/') throw InputError(path, 0, 0, "", "not a file name");
  const std::string folder = Folder(path);
  struct stat st {};
  if (::stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    throw InputError(path, 0, 0, "", "cannot write: folder '" + folder + "' does not exist");
  }
  // rename() would replace a device node or a FIFO by a regular file: refuse instead.
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw InputError(path, 0, 0, "",
                     std::string("cannot write: the path is ") + KindOf(st.st_mode) +
                         "; wmrid writes its outputs only to regular files or new paths");
  }
  // A unique name in the same folder (so rename is atomic); O_EXCL guards against collisions
  // with other processes and threads, mode 0666 is then reduced by the umask as for any file.
  static std::atomic<unsigned> counter{0};
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = folder + "/." + BaseName(path) + ".tmp." + std::to_string(::getpid()) + "." +
          std::to_string(counter++);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    throw InputError(path, 0, 0, "", std::string("cannot write: ") + std::strerror(errno));
  }
  const auto fail = [&](const char* step) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw InputError(path, 0, 0, "", std::string("cannot write (") + step + "): " + std::strerror(err));
  };
  if (!WriteAll(fd, content)) fail("write");
  if (::fsync(fd) != 0) fail("fsync");
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) fail("close");
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("rename");
  // Make the rename itself durable; a failure here no longer affects the file's content.
  const int dfd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::string ReadFileBytes(const std::string& path) {
  // O_NONBLOCK: opening a FIFO for reading must not wait for a writer; the descriptor's own
  // fstat then decides, so the file cannot be swapped between the check and the read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, 0, 0, "", std::string("cannot read: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(path, 0, 0, "", std::string("cannot read: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(path, 0, 0, "", "cannot read: is a folder");
  if (!S_ISREG(st.st_mode)) {
    throw InputError(path, 0, 0, "",
                     std::string("cannot read: the path is ") + KindOf(st.st_mode) +
                         "; wmrid reads its inputs only from regular files");
  }
  const auto too_large = [&] {
    return InputError(path, 0, 0, "",
                      "cannot read: larger than the input limit of " + std::to_string(kMaxInputBytes >> 20) + " MiB");
  };
  if (static_cast<std::uint64_t>(st.st_size) > kMaxInputBytes) throw too_large();
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  // Read straight into the string, sized from fstat plus one byte so that a file that grew while
  // it was read is seen (and read on, up to the limit).
  std::string bytes(static_cast<std::size_t>(st.st_size) + 1, '\0');
  std::size_t size = 0;
  for (;;) {
    if (size == bytes.size()) bytes.resize(std::min<std::size_t>(2 * bytes.size(), kMaxInputBytes + 1));
    const ssize_t n = ::read(fd, bytes.data() + size, bytes.size() - size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(path, 0, 0, "", std::string("cannot read: ") + std::strerror(errno));
    }
    if (n == 0) break;
    size += static_cast<std::size_t>(n);
    if (size > kMaxInputBytes) throw too_large();  // the file grew while it was read
  }
  bytes.resize(size);
  return bytes;
}

void PrepareOutputFolder(const std::string& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw InputError(folder, 0, 0, "", "cannot create the output folder: " + ec.message());
  const fs::path probe = fs::path(folder) / ".wmrid-write-probe";
  {
    std::ofstream f(probe);
    if (!f || !(f << "x") || !f.flush()) {
      throw InputError(folder, 0, 0, "", "the output folder is not writable");
    }
  }
  fs::remove(probe, ec);
}

}  // namespace wmrid
