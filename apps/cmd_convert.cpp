// wmrid convert-params: a parameter file of the old CONCIC III schema to a robot description.
#include "common.hpp"
#include "wmrid/datasets/params_io.hpp"

namespace wmrid::app {
void AddConvertParamsCommand(CLI::App& app) {
  auto a = std::make_shared<std::array<std::string, 2>>();
  CLI::App* sub = app.add_subcommand("convert-params", "Convert an old-schema CONCIC III parameter file to a robot description");
  sub->add_option("--in", (*a)[0], "parameter file of the old schema (geometry.*, wheel.*, drive.*)")->required();
  sub->add_option("--out", (*a)[1], "robot description to write (YAML/JSON by extension; never the input)")->required();
  sub->callback([a] { ConvertOldSchemaParams((*a)[0], (*a)[1]); });
}
}  // namespace wmrid::app
