// Helpers for the datasets tests: a scratch folder per test and InputError expectations.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "wmrid/datasets/error.hpp"

namespace wmrid::test {

// A fresh folder under the system temp folder, removed with everything in it at the end.
class ScratchDir {
 public:
  ScratchDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "wmrid-datasets-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) std::abort();
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::string path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // Writes `content` byte for byte and returns the file's path.
  std::string Write(const std::string& name, const std::string& content) const {
    const std::string p = File(name);
    std::ofstream out(p, std::ios::binary);
    out << content;
    return p;
  }

 private:
  std::string path_;
};

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct Expected {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key;
  std::string message_part;  // must occur in the message
};

// Runs `f`, which must throw InputError with exactly the expected location.
inline void ExpectInputError(const std::function<void()>& f, const Expected& e) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown (expected '" << e.message_part << "')";
  } catch (const InputError& err) {
    EXPECT_EQ(err.file, e.file) << err.what();
    EXPECT_EQ(err.line, e.line) << err.what();
    EXPECT_EQ(err.column, e.column) << err.what();
    EXPECT_EQ(err.key, e.key) << err.what();
    EXPECT_NE(err.message.find(e.message_part), std::string::npos)
        << "message '" << err.message << "' lacks '" << e.message_part << "'";
  } catch (const std::exception& other) {
    ADD_FAILURE() << "wrong exception type: " << other.what();
  }
}

}  // namespace wmrid::test
