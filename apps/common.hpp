// Shared plumbing of the wmrid subcommands: exit statuses (DESIGN.md §7), a tiny JSON writer for
// `--json`, and human output on stderr.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "wmrid/datasets/json.hpp"

namespace wmrid::app {

// Exit statuses of DESIGN.md §7.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNoResult = 3;

// Thrown by a subcommand for "no usable result" (solver failed, not identifiable, infeasible).
struct NoResult : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Thrown by a subcommand for a bad flag combination or value (exit 2).
struct BadArgument : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A JSON value built in memory and printed once (objects keep insertion order).
class Json {
 public:
  Json() : v_(nullptr) {}
  Json(std::nullptr_t) : v_(nullptr) {}
  Json(double d) : v_(d) {}
  Json(int i) : v_(static_cast<double>(i)) {}
  Json(std::size_t i) : v_(static_cast<double>(i)) {}
  Json(bool b) : v_(b) {}
  Json(const char* s) : v_(std::string(s)) {}
  Json(std::string s) : v_(std::move(s)) {}
  static Json Object() { Json j; j.v_ = Obj{}; return j; }
  static Json Array() { Json j; j.v_ = Arr{}; return j; }
  template <typename T>
  static Json Array(const std::vector<T>& xs) {
    Json j = Array();
    for (const auto& x : xs) j.Push(Json(x));
    return j;
  }
  // Object member (created if absent).
  Json& operator[](const std::string& key) {
    if (std::holds_alternative<std::nullptr_t>(v_)) v_ = Obj{};
    auto& o = std::get<Obj>(v_);
    for (auto& kv : o) if (kv.first == key) return *kv.second;
    o.emplace_back(key, std::make_shared<Json>());
    return *o.back().second;
  }
  void Push(Json j) {
    if (std::holds_alternative<std::nullptr_t>(v_)) v_ = Arr{};
    std::get<Arr>(v_).push_back(std::make_shared<Json>(std::move(j)));
  }
  std::string Dump(int indent = 2) const {
    std::ostringstream os;
    Write(os, indent, 0);
    return os.str();
  }

 private:
  using Obj = std::vector<std::pair<std::string, std::shared_ptr<Json>>>;
  using Arr = std::vector<std::shared_ptr<Json>>;
  static void Escape(std::ostream& os, const std::string& s) {
    os << '"';
    for (unsigned char c : s) {
      if (c == '"' || c == '\\') os << '\\' << c;
      else if (c == '\n') os << "\\n";
      else if (c < 0x20) { char b[8]; std::snprintf(b, sizeof b, "\\u%04x", c); os << b; }
      else os << c;
    }
    os << '"';
  }
  void Write(std::ostream& os, int indent, int depth) const {
    const std::string pad(indent * (depth + 1), ' '), end(indent * depth, ' ');
    const char* nl = indent > 0 ? "\n" : "";
    if (std::holds_alternative<std::nullptr_t>(v_)) os << "null";
    else if (auto* d = std::get_if<double>(&v_)) {
      if (!std::isfinite(*d)) { os << "null"; return; }
      char b[32];
      std::snprintf(b, sizeof b, "%.10g", *d);
      os << b;
    } else if (auto* b = std::get_if<bool>(&v_)) os << (*b ? "true" : "false");
    else if (auto* s = std::get_if<std::string>(&v_)) Escape(os, *s);
    else if (auto* o = std::get_if<Obj>(&v_)) {
      if (o->empty()) { os << "{}"; return; }
      os << '{' << nl;
      for (std::size_t i = 0; i < o->size(); ++i) {
        os << pad;
        Escape(os, (*o)[i].first);
        os << ": ";
        (*o)[i].second->Write(os, indent, depth + 1);
        os << (i + 1 < o->size() ? "," : "") << nl;
      }
      os << end << '}';
    } else {
      const auto& a = std::get<Arr>(v_);
      if (a.empty()) { os << "[]"; return; }
      os << '[' << nl;
      for (std::size_t i = 0; i < a.size(); ++i) {
        os << pad;
        a[i]->Write(os, indent, depth + 1);
        os << (i + 1 < a.size() ? "," : "") << nl;
      }
      os << end << ']';
    }
  }
  std::variant<std::nullptr_t, double, bool, std::string, Obj, Arr> v_;
};

// Prints the JSON object on stdout (the only thing `--json` prints there).
inline void PrintJson(const Json& j) { std::printf("%s\n", j.Dump().c_str()); }
inline void PrintJson(const wmrid::Json& j) { std::printf("%s\n", DumpJson(j).c_str()); }

// Human-readable text: stderr when --json owns stdout, else stdout.
inline void Say(bool json_mode, const std::string& text) {
  std::fputs(text.c_str(), json_mode ? stderr : stdout);
}

// Progress lines go to stderr.
inline void Progress(const std::string& text) {
  std::fflush(stdout);  // keep stdout and stderr in order on a terminal
  std::fprintf(stderr, "%s\n", text.c_str());
}

// Each subcommand registers itself here (one file each: cmd_<name>.cpp).
void AddDemoCommand(CLI::App& app);       // cmd_demo.cpp
void AddCompareCommand(CLI::App& app);    // cmd_compare.cpp
void AddSimulateCommand(CLI::App& app);   // cmd_simulate.cpp
void AddCalibrateCommand(CLI::App& app);  // cmd_calibrate.cpp
void AddTrajectoryCommand(CLI::App& app); // cmd_trajectory.cpp
void AddRunCommand(CLI::App& app);        // cmd_run.cpp
void AddScoreCommand(CLI::App& app);      // cmd_score.cpp
void AddIdentifyCommand(CLI::App& app);   // cmd_identify.cpp
void AddImportCommand(CLI::App& app);     // cmd_import.cpp


// Registers every subcommand on `app`.
void AddAllCommands(CLI::App& app);
// Parses and runs one command line, mapping failures to the exit statuses above.
int RunCommandLine(int argc, char** argv);
int RunCommandLine(const std::vector<std::string>& args);  // without the program name

}  // namespace wmrid::app
