// The shipped robot descriptions by name, relative to the project root (datasets/robots/README.md):
// CONCIC III's two live with its data (datasets/concic3/nominal.yaml and truth.yaml, the files every
// CONCIC III job reads), the other robots in datasets/robots/.
#pragma once

#include <string>
#include <vector>

namespace wmrid {

inline std::string ShippedRobotPath(const std::string& name) {
  if (name == "concic3") return "datasets/concic3/nominal.yaml";
  if (name == "concic3_truth") return "datasets/concic3/truth.yaml";
  return "datasets/robots/" + name + ".yaml";
}

inline const std::vector<std::string>& ShippedRobots() {
  static const std::vector<std::string> names = {"concic3", "concic3_truth", "differential_drive", "tricycle", "omni",
                                                 "skid_steer_4w"};
  return names;
}

}  // namespace wmrid
