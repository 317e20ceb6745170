// The site's gravity (RobotParams::site.gravity_mps2, the parameter files' site.gravity_mps2):
// one g for the plant, the controllers and the identification's residuals. A plant at g = 9.81
// identified with g = 9.81 declared recovers the load's first moment within 3 sigma; declaring
// standard gravity instead moves it by more than its sigma (the residuals use the declared g).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "runs.hpp"
#include "spread.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::id {
namespace {

namespace fs = std::filesystem;

const Estimate& Find(const FitResult& r, const std::string& name) {
  for (const auto* list : {&r.parameters, &r.base})
    for (const auto& e : *list)
      if (e.name == name && e.estimated) return e;
  throw std::runtime_error("no estimate " + name);
}

TEST(Gravity, DefaultIsStandardAndTheModelsUseIt) {
  const RobotConfig nominal = test::Nominal();
  EXPECT_EQ(nominal.physical.site.gravity_mps2, kStandardGravity_mps2);
  RobotParams<double> p = test::Truth().physical;
  p.load.present = true;
  const double w0 = LoadPendulumFrequency(p);
  p.site.gravity_mps2 = 9.81;
  EXPECT_NEAR(LoadPendulumFrequency(p) / w0, std::sqrt(9.81 / kStandardGravity_mps2), 1e-15);
  // The Jet cast keeps it.
  EXPECT_EQ(p.Cast<double>().site.gravity_mps2, 9.81);
}

TEST(Gravity, ParameterFileKeyRoundTripsAndIsChecked) {
  const fs::path dir = fs::temp_directory_path() / ("wmrid_gravity_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  RobotConfig c = test::Nominal();
  // Standard gravity is not written, so the shipped files and goldens keep their text.
  EXPECT_EQ(FormatParams(c, "yaml").find("gravity"), std::string::npos);
  c.physical.site.gravity_mps2 = 9.81;
  for (const char* ext : {"yaml", "json"}) {
    const std::string path = (dir / (std::string("g.") + ext)).string();
    WriteParams(path, c);
    EXPECT_EQ(ReadParams(path).physical.site.gravity_mps2, 9.81) << ext;
  }
  const std::string text = FormatParams(c, "yaml");
  for (const char* bad : {"98.1", "0.0", ".nan", "9.6"}) {
    std::string t = text;
    t.replace(t.find("9.81"), 4, bad);
    const std::string path = (dir / "bad.yaml").string();
    std::ofstream(path) << t;
    try {
      ReadParams(path);
      ADD_FAILURE() << "gravity_mps2: " << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("key 'gravity_mps2'"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

TEST(Gravity, APlantAt9p81IdentifiedWith9p81RecoversTheLoadFirstMoment) {
  RobotConfig truth = test::Truth(), nominal = test::Nominal();
  truth.physical.site.gravity_mps2 = 9.81;
  const std::vector<RunLog> logs = test::JointRuns(truth, nominal, 900);
  const IdentifyConfig cfg = DefaultConfig();
  const std::string name = "base.load_first_moment_kgm";
  const double f_true = test::TruthValue(truth, name);

  RobotConfig declared = nominal;
  declared.physical.site.gravity_mps2 = 9.81;
  const FitResult r = EstimateEquationError(ConditionRuns(logs, declared, cfg), declared, cfg);
  const Estimate& f = Find(r, name);
  const double z = (f.value - f_true) / f.std;
  const FitResult s = EstimateEquationError(ConditionRuns(logs, nominal, cfg), nominal, cfg);
  const Estimate& fs_ = Find(s, name);
  const double z_standard = (fs_.value - f_true) / fs_.std;
  std::printf("  %s: g = 9.81 declared %.6g +- %.3g (truth %.6g, %+.2f sigma); standard g declared %.6g +- %.3g (%+.2f sigma)\n",
              name.c_str(), f.value, f.std, f_true, z, fs_.value, fs_.std, z_standard);
  EXPECT_LE(std::abs(z), 3.0);
  const Estimate& w = Find(r, kPendulumFrequencyName);
  EXPECT_LE(std::abs(w.value - test::TruthValue(truth, kPendulumFrequencyName)), 3 * w.std);
  // The declared g reaches the residuals: the two fits differ by more than the sigma.
  EXPECT_GT(std::abs(fs_.value - f.value), f.std);
}

}  // namespace
}  // namespace wmrid::id
