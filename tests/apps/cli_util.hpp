// Runs the built `wmrid` command (path in WMRID_BIN, set by CTest) and captures what it did.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace wmrid::test {

struct CliResult {
  int status = -1;
  std::string out, err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

inline CliResult RunWmrid(const std::string& args) {
  const char* bin = std::getenv("WMRID_BIN");
  const std::string exe = bin ? bin : "build/apps/wmrid";
  const auto dir = std::filesystem::temp_directory_path() / ("wmrid_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "out").string(), err = (dir / "err").string();
  const std::string cmd = exe + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int raw = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

// A fresh, empty scratch folder for one test.
inline std::filesystem::path ScratchDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("wmrid_test_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The text of the JSON array `key` in `json`, from the key to its closing bracket ("" if absent):
// enough to ask which names a list such as "not_identifiable" holds.
inline std::string JsonArrayText(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return "";
  return json.substr(at, json.find(']', at) - at);
}

}  // namespace wmrid::test
