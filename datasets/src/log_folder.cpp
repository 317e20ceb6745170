#include "wmrid/datasets/log_folder.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace wmrid {

namespace fs = std::filesystem;

std::vector<std::string> CollectRunLogs(const std::vector<std::string>& logs, const std::string& folder,
                                        const std::vector<std::string>& hold_out, const std::string& folder_option) {
  std::vector<std::string> out = logs;
  if (!folder.empty()) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) throw std::invalid_argument(folder_option + " " + folder + ": not a folder");
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(folder))
      if (e.is_regular_file() && e.path().extension() == ".csv") found.push_back(e.path().string());
    std::sort(found.begin(), found.end());
    if (found.empty()) throw std::invalid_argument(folder_option + " " + folder + ": no *.csv run log in the folder");
    // A hold-out run found in the folder is held out, not fitted.
    std::set<std::string> held;
    for (const auto& h : hold_out) held.insert(fs::weakly_canonical(h, ec).string());
    for (const auto& f : found)
      if (!held.count(fs::weakly_canonical(f, ec).string())) out.push_back(f);
  }
  if (out.empty()) throw std::invalid_argument("no run log to fit: give --log F (repeatable) or " + folder_option + " DIR");
  return out;
}

std::string UniqueRunName(const std::string& path, std::set<std::string>* taken) {
  std::string base = fs::path(path).stem().string();
  if (base.empty()) base = "run";
  std::string name = base;
  for (int i = 2; taken->count(name); ++i) name = base + "_" + std::to_string(i);
  taken->insert(name);
  return name;
}

}  // namespace wmrid
