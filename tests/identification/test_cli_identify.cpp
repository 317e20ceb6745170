// `wmrid identify` end to end: logs made in the test on truth.yaml (runs.hpp), the calibration
// from `wmrid calibrate all` on the shipped bench data; bad input gives exit 2 naming the file and
// the key or line, a standing-still log exit 3, and neither writes any output.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "cli_util.hpp"
#include "runs.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

namespace fs = std::filesystem;
using test::RunWmrid;
using test::ScratchDir;

void WriteText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

// The value of "key": number in the first object named `object` of a JSON text.
double JsonNumber(const std::string& json, const std::string& object, const std::string& key) {
  const auto at = json.find("\"" + object + "\"");
  if (at == std::string::npos) return NAN;
  const std::regex re("\"" + key + "\": (-?[0-9.eE+-]+)");
  std::smatch m;
  const std::string rest = json.substr(at);
  if (!std::regex_search(rest, m, re)) return NAN;
  return std::stod(m[1]);
}

class CliIdentify : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(ScratchDir("identify_fixture"));
    const auto r = RunWmrid("calibrate all --dir datasets/concic3/calibration --out " + (*dir_ / "cal.yaml").string());
    ASSERT_EQ(r.status, 0) << r.err;
    const RobotConfig truth = test::Truth(), nominal = test::Nominal();
    fs::create_directories(*dir_ / "runs");
    WriteRunLog((*dir_ / "runs" / "SL_2.csv").string(), test::MakePresetRun("SL_2", truth, nominal, 301));
    WriteRunLog((*dir_ / "runs" / "LC_2.csv").string(), test::MakePresetRun("LC_2", truth, nominal, 302));
    WriteRunLog((*dir_ / "runs" / "swing.csv").string(), test::MakeSwingRelease(truth, 303));
    WriteRunLog((*dir_ / "SL_1.csv").string(), test::MakePresetRun("SL_1", truth, nominal, 304));
    WriteRunLog((*dir_ / "SL_2b.csv").string(), test::MakePresetRun("SL_2", truth, nominal, 305));
    WriteRunLog((*dir_ / "still.csv").string(), test::MakeStill(truth, 306));
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string F(const std::string& name) { return (*dir_ / name).string(); }
  static std::string Base() {
    return "identify --params datasets/concic3/nominal.yaml --calibration " + F("cal.yaml");
  }
  static fs::path* dir_;
};
fs::path* CliIdentify::dir_ = nullptr;

TEST_F(CliIdentify, JointFitWritesParamsJsonAndReport) {
  const fs::path d = ScratchDir("identify_ok");
  const std::string out = (d / "identified.yaml").string();
  const auto r = RunWmrid(Base() + " --log-dir " + F("runs") + " --hold-out " + F("SL_1.csv") + " --out " + out +
                          " --report " + (d / "rep").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  // The file loads as a complete parameter set with a std section (as `run`/`compare` read it).
  ParamStd std_out;
  const RobotConfig id = ReadParams(out, &std_out);
  EXPECT_EQ(id.robot, "concic3");
  EXPECT_TRUE(std_out.std.count("tire.rolling_coefficient"));
  const RobotConfig truth = test::Truth();
  EXPECT_NEAR(EffectiveMass(id.physical) / EffectiveMass(truth.physical), 1.0, 0.01);
  // JSON on stdout, text on stderr.
  ASSERT_EQ(r.out.front(), '{') << r.out;
  for (const char* key : {"\"parameters\"", "\"not_identifiable\"", "\"fit\"", "\"solver\"", "\"correlation\"",
                          "\"interval95\"", "\"base.load_pendulum_frequency_radps\"", "\"SL_1\"", "\"swing\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
  EXPECT_NE(r.err.find("current input: DAC command"), std::string::npos) << r.err;
  const double m = JsonNumber(r.out, "base.effective_mass_kg", "value");
  const double s = JsonNumber(r.out, "base.effective_mass_kg", "std");
  EXPECT_NEAR(m, EffectiveMass(truth.physical), 4 * s);
  // Held-out straight line: identified parameters reproduce the wheel angles, the nominal ones less.
  const auto at = r.out.find("\"SL_1\"");
  ASSERT_NE(at, std::string::npos);
  const std::string held = r.out.substr(at);
  EXPECT_NE(held.find("\"used\": false"), std::string::npos);
  const double fit_id = JsonNumber(held, "identified", "wheel_left_rad");
  const double fit_nom = JsonNumber(held, "nominal", "wheel_left_rad");
  EXPECT_GE(fit_id, 95.0);
  EXPECT_LT(fit_nom, fit_id - 10.0);
  // The swing runs' offsets (logged less pendulum angle): about the floor's half count, 0.51 mrad.
  for (const char* run : {"\"LC_2\"", "\"swing\": {"}) {
    const auto ra = r.out.find(run, r.out.find("\"fit\""));
    ASSERT_NE(ra, std::string::npos) << run;
    const double off = JsonNumber(r.out.substr(ra), "swing_offset_rad", "value");
    EXPECT_LT(off, -0.0003) << run;
    EXPECT_GT(off, -0.0008) << run;
    EXPECT_GT(JsonNumber(r.out.substr(ra), "swing_offset_rad", "std"), 0.0) << run;
  }
  // The report folder.
  for (const char* f : {"identification.json", "identification.txt", "SL_2_equation_error.png", "SL_2_simulation.png",
                        "LC_2_equation_error.png", "SL_1_simulation.png", "swing_equation_error.png"})
    EXPECT_TRUE(fs::exists(d / "rep" / f)) << f;
  EXPECT_EQ(test::Slurp((d / "rep" / "identification.json").string()), r.out);
  const std::string txt = test::Slurp((d / "rep" / "identification.txt").string());
  EXPECT_NE(txt.find("±"), std::string::npos);
  EXPECT_NE(txt.find("95 %"), std::string::npos);
  EXPECT_NE(txt.find("swing offset (logged less pendulum angle): "), std::string::npos);
}

TEST_F(CliIdentify, StraightLinesOnlyReportYawAndLoadNotIdentifiable) {
  const fs::path d = ScratchDir("identify_sl");
  const auto r = RunWmrid(Base() + " --log " + F("runs/SL_2.csv") + " --log " + F("SL_1.csv") + " --out " +
                          (d / "id.yaml").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string list = test::JsonArrayText(r.out, "not_identifiable");
  ASSERT_FALSE(list.empty());
  for (const char* n : {"base.effective_yaw_inertia_kgm2", "load.mass_kg", "base.load_first_moment_kgm"})
    EXPECT_NE(list.find(n), std::string::npos) << n << "\n" << list;
  EXPECT_EQ(list.find("base.effective_mass_kg"), std::string::npos);
}

TEST_F(CliIdentify, StandingStillIsNotIdentifiableExit3) {
  const fs::path d = ScratchDir("identify_still");
  const auto r = RunWmrid(Base() + " --log " + F("still.csv") + " --out " + (d / "id.yaml").string() + " --report " +
                          (d / "rep").string());
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("not identifiable"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(d / "id.yaml"));
  EXPECT_FALSE(fs::exists(d / "rep"));
}

struct BadCase {
  const char* name;
  const char* expect;  // substring of the message
};

// Each case edits a good log (or the config) and must give exit 2, the file in the message, no output.
TEST_F(CliIdentify, BadInputExit2NamesFileAndWritesNothing) {
  const std::string good = test::Slurp(F("SL_1.csv"));
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
  };
  // Missing column: rename the header of wheel_left_rad.
  std::string missing = replace(good, "wheel_left_rad", "wheel_lft_rad");
  // Another robot.
  std::string robot = replace(good, "# robot: concic3", "# robot: other_wmr");
  // Too short: metadata, header and 5 rows.
  std::string shortlog;
  {
    std::istringstream is(good);
    std::string line;
    int data = 0;
    while (std::getline(is, line) && data < 6) {
      shortlog += line + "\n";
      if (line.rfind("#", 0) != 0) ++data;
    }
  }
  // NaN: the wheel angle of the 20th data row.
  std::string nan = good;
  {
    std::size_t at = nan.find("\nt_s") != std::string::npos ? nan.find("\nt_s") : nan.find("t_s");
    for (int i = 0; i < 20; ++i) at = nan.find('\n', at + 1);
    const auto comma = nan.find(',', at);
    const auto next = nan.find_first_of(",\n", comma + 1);
    nan.replace(comma + 1, next - comma - 1, "nan");
  }
  // Another control period: the same rows stamped at 0.05 s.
  std::string period = replace(good, "# control_period_s: 0.1", "# control_period_s: 0.05");
  {
    RunLog log = ReadRunLog(F("SL_1.csv"));
    log.control_period_s = 0.05;
    for (std::size_t k = 0; k < log.size(); ++k) log.t_s[k] = 0.05 * static_cast<double>(k);
    period = FormatRunLog(log);
  }
  const fs::path d = ScratchDir("identify_bad");
  const std::vector<std::pair<std::string, std::string>> logs = {
      {"missing", missing}, {"robot", robot}, {"short", shortlog}, {"nan", nan}, {"period", period}};
  const std::map<std::string, std::string> expect = {{"missing", "wheel_left_rad"},
                                                     {"robot", "robot"},
                                                     {"short", ""},
                                                     {"nan", "non-finite"},
                                                     {"period", "control_period_s"}};
  for (const auto& [name, text] : logs) {
    const fs::path log = d / (name + ".csv");
    WriteText(log, text);
    const auto r = RunWmrid(Base() + " --log " + F("runs/SL_2.csv") + " --log " + log.string() + " --out " +
                            (d / "id.yaml").string() + " --report " + (d / "rep").string());
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find(log.string()), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find(expect.at(name)), std::string::npos) << name << ": " << r.err;
    EXPECT_FALSE(fs::exists(d / "id.yaml")) << name;
    EXPECT_FALSE(fs::exists(d / "rep")) << name;
  }
  // A config naming an unknown parameter.
  WriteText(d / "cfg.yaml", "parameters:\n  - { name: body.mass_kg, status: free }\n  - { name: body.colour, status: free }\n");
  const auto r = RunWmrid(Base() + " --log " + F("runs/SL_2.csv") + " --config " + (d / "cfg.yaml").string() +
                          " --out " + (d / "id.yaml").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find((d / "cfg.yaml").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("parameters[1].name"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("body.colour"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "id.yaml"));
}

// The solver's threads from --threads or WMRID_THREADS: the same parameter file either way (the
// least squares adds its per-block sums in the blocks' order); a bad WMRID_THREADS is exit 2
// naming the variable, nothing written.
TEST_F(CliIdentify, ThreadCountFromOptionOrEnvironment) {
  const fs::path d = ScratchDir("identify_threads");
  const std::string fit = Base() + " --log-dir " + F("runs") + " --config " + (d / "ls.yaml").string();
  WriteText(d / "ls.yaml", "instruments: { type: none }\n");
  const auto one = RunWmrid(fit + " --threads 1 --out " + (d / "one.yaml").string());
  ASSERT_EQ(one.status, 0) << one.err;
  ::setenv("WMRID_THREADS", "2", 1);
  const auto two = RunWmrid(fit + " --out " + (d / "two.yaml").string());
  EXPECT_EQ(two.status, 0) << two.err;
  EXPECT_EQ(test::Slurp((d / "one.yaml").string()), test::Slurp((d / "two.yaml").string()));
  ::setenv("WMRID_THREADS", "two", 1);
  const auto bad = RunWmrid(fit + " --out " + (d / "bad.yaml").string());
  ::unsetenv("WMRID_THREADS");
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("WMRID_THREADS=two"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(d / "bad.yaml"));
}

TEST_F(CliIdentify, ReadbackCurrentIsSaid) {
  const fs::path d = ScratchDir("identify_rb");
  const auto r = RunWmrid(Base() + " --log-dir " + F("runs") + " --current readback --out " + (d / "id.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("current input: amplifier read-back"), std::string::npos) << r.out;
  EXPECT_NO_THROW(ReadParams((d / "id.json").string()));
}

// A current-only log (no DAC columns: a robot whose controller logs currents, or one driven by
// hand) is fitted on its read-back currents and validated by simulating the model under those
// currents; the JSON says which input drove the simulation, and the identified model predicts
// the wheels far better than the nominal one (the nominal inertia is 20 % high, friction half).
TEST_F(CliIdentify, CurrentOnlyLogsAreValidatedUnderTheirLoggedCurrents) {
  const fs::path d = ScratchDir("identify_current_only");
  fs::create_directories(d / "runs");
  for (const char* name : {"SL_2.csv", "LC_2.csv", "swing.csv"}) {
    RunLog log = ReadRunLog(F(std::string("runs/") + name));
    log.dac_left_V.clear();
    log.dac_right_V.clear();
    WriteRunLog((d / "runs" / name).string(), log);
  }
  const auto r = RunWmrid(Base() + " --log-dir " + (d / "runs").string() + " --current readback --validate --json --out " +
                          (d / "id.yaml").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"validation_input\": \"logged_currents\""), std::string::npos) << r.out;
  for (const char* run : {"SL_2", "LC_2"}) {
    const auto at = r.out.find("\"" + std::string(run) + "\": {");
    ASSERT_NE(at, std::string::npos) << run;
    const std::string fit = r.out.substr(at);
    const double identified = JsonNumber(fit, "identified", "wheel_left_rad");
    const double nominal = JsonNumber(fit, "nominal", "wheel_left_rad");
    EXPECT_GT(identified, 95.0) << run;
    EXPECT_GT(identified, nominal + 10.0) << run;
  }
  const auto text = RunWmrid(Base() + " --log-dir " + (d / "runs").string() + " --current readback --validate --out " +
                             (d / "id2.yaml").string());
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("the logged currents where a run"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find(" currents "), std::string::npos) << text.out;
}

// Without the swing release the load mass is barely determined (read-back current: 219 +- 328 kg,
// truth 20, where it used to be reported with exit 0): a sigma above the value is no estimate.
TEST_F(CliIdentify, ALoadMassWithoutTheSwingRunIsNoResult) {
  const fs::path d = ScratchDir("identify_rb_noswing");
  const auto r = RunWmrid(Base() + " --log " + F("runs/SL_2.csv") + " --log " + F("runs/LC_2.csv") +
                          " --current readback --out " + (d / "id.json").string());
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("load.mass_kg = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("its sigma exceeds its magnitude, so it is not an estimate"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "id.json"));
}

// --method output-error (multiple shooting from the equation-error estimate): the same outputs as
// the equation error, the method named in the JSON and the report, the equation-error start and
// the agreement of the two methods beside the estimate, and a parameter file `run` loads.
TEST_F(CliIdentify, OutputErrorSaysItsMethodAndItsFileRuns) {
  const fs::path d = ScratchDir("identify_oe");
  const std::string out = (d / "identified.yaml").string();
  const auto r = RunWmrid(Base() + " --method output-error --log-dir " + F("runs") + " --hold-out " + F("SL_1.csv") +
                          " --out " + out + " --report " + (d / "rep").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(r.out.front(), '{') << r.out;
  EXPECT_NE(r.out.find("\"method\": \"output-error\""), std::string::npos);
  const auto start = r.out.find("\"start\"");
  ASSERT_NE(start, std::string::npos);
  EXPECT_NE(r.out.find("\"method\": \"equation-error\"", start), std::string::npos);
  for (const char* key : {"\"agreement\"", "\"within_combined_std\"", "\"parameters\"", "\"not_identifiable\"", "\"fit\"",
                          "\"solver\"", "\"output-error\"", "\"residual_autocorrelation\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
  EXPECT_NE(r.out.find("floor disturbance as process noise"), std::string::npos);
  const RobotConfig truth = test::Truth();
  const double m = JsonNumber(r.out, "base.effective_mass_kg", "value");
  EXPECT_NEAR(m, EffectiveMass(truth.physical), 0.01 * EffectiveMass(truth.physical));
  // Held-out straight line simulated with the identified parameters.
  const std::string held = r.out.substr(r.out.find("\"SL_1\""));
  EXPECT_GE(JsonNumber(held, "identified", "wheel_left_rad"), 95.0);
  // Report: the method in the heading, the agreement section, the shooting plots instead of the
  // equation-error ones.
  const std::string txt = test::Slurp((d / "rep" / "identification.txt").string());
  EXPECT_NE(txt.find("wmrid identify: output error (multiple shooting"), std::string::npos) << txt;
  EXPECT_NE(txt.find("agreement with the equation-error start"), std::string::npos);
  EXPECT_EQ(test::Slurp((d / "rep" / "identification.json").string()), r.out);
  for (const char* f : {"SL_2_output_error.png", "LC_2_output_error.png", "swing_output_error.png", "SL_2_simulation.png",
                        "SL_1_simulation.png"})
    EXPECT_TRUE(fs::exists(d / "rep" / f)) << f;
  EXPECT_FALSE(fs::exists(d / "rep" / "SL_2_equation_error.png"));
  // The identified file drives a controller in `wmrid run`.
  ParamStd std_out;
  EXPECT_NO_THROW(ReadParams(out, &std_out));
  EXPECT_TRUE(std_out.std.count("tire.rolling_coefficient"));
  const auto run = RunWmrid("run --plant datasets/concic3/truth.yaml --controller CT --controller-params " + out +
                            " --trajectory SL_2 --seed 7 --log " + (d / "run.csv").string());
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NO_THROW(ReadRunLog((d / "run.csv").string()));
  // And the default method says its name too.
  const auto ee = RunWmrid(Base() + " --log-dir " + F("runs") + " --out " + (d / "ee.yaml").string() + " --json");
  ASSERT_EQ(ee.status, 0) << ee.err;
  EXPECT_NE(ee.out.find("\"method\": \"equation-error\""), std::string::npos);
  EXPECT_EQ(ee.out.find("\"agreement\""), std::string::npos);
  EXPECT_NE(ee.err.find("wmrid identify: equation error over 3 run(s)"), std::string::npos) << ee.err;
}

// Bad method names and configs the output error cannot take: exit 2, the key named, no output.
TEST_F(CliIdentify, OutputErrorBadCombinationsExit2) {
  const fs::path d = ScratchDir("identify_oe_bad");
  const std::string tail = " --log " + F("runs/SL_2.csv") + " --out " + (d / "id.yaml").string() + " --report " +
                           (d / "rep").string();
  const auto unknown = RunWmrid(Base() + " --method output_error" + tail);
  EXPECT_EQ(unknown.status, 2) << unknown.err;
  EXPECT_NE(unknown.err.find("--method"), std::string::npos) << unknown.err;
  const std::vector<std::pair<std::string, std::string>> configs = {
      {"robust_loss: { type: huber, scale: 3.0 }\n", "robust_loss.type"},
      {"output_error: { noise: white }\n", "output_error.noise"},
      {"output_error: { disturbance_passes: -1 }\n", "output_error.disturbance_passes"},
      {"output_error: { disturbance_std_Nm: 0 }\n", "output_error.disturbance_std_Nm"},
      {"output_error: { segment_length: 5 }\n", "output_error.segment_length"}};
  int i = 0;
  for (const auto& [text, key] : configs) {
    const fs::path cfg = d / ("cfg" + std::to_string(i++) + ".yaml");
    WriteText(cfg, "%YAML:1.0\n---\n" + text);
    const auto r = RunWmrid(Base() + " --method output-error --config " + cfg.string() + tail);
    EXPECT_EQ(r.status, 2) << key << ": " << r.err;
    EXPECT_NE(r.err.find(cfg.string()), std::string::npos) << key << ": " << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << key << ": " << r.err;
    EXPECT_FALSE(fs::exists(d / "id.yaml")) << key;
    EXPECT_FALSE(fs::exists(d / "rep")) << key;
  }
  const auto still = RunWmrid(Base() + " --method output-error --log " + F("still.csv") + " --out " +
                              (d / "id.yaml").string() + " --report " + (d / "rep").string());
  EXPECT_EQ(still.status, 3) << still.err;
  EXPECT_NE(still.err.find("not identifiable"), std::string::npos) << still.err;
  EXPECT_FALSE(fs::exists(d / "id.yaml"));
  EXPECT_FALSE(fs::exists(d / "rep"));
}

// The output error on the shipped runs (one joint fit, default config): its estimates within the tolerances of the truth, and in agreement with the equation error
// within the combined sigma on the effective mass, C_f and the load mass. Measured (this build):
// effective mass OE -0.17 % (EE -0.14 %), C_f -0.38 % (EE -0.32 %), load mass +0.11 % (EE +0.28 %),
// all within 0.2 combined sigma; yaw inertia +1.02 % +- 1.21 %; pendulum frequency +0.000 %.
std::string ShippedOutputErrorJson() {
  static const std::string json = [] {
    const fs::path d = ScratchDir("identify_oe_shipped");
    const auto cal = d / "cal.yaml";
    const auto c = RunWmrid("calibrate all --dir datasets/concic3/calibration --out " + cal.string());
    if (c.status != 0) return std::string();
    const auto r = RunWmrid("identify --params datasets/concic3/nominal.yaml --calibration " + cal.string() +
                            " --method output-error --log-dir datasets/concic3/runs --out " + (d / "id.yaml").string() +
                            " --json");
    return r.status == 0 ? r.out : std::string();
  }();
  return json;
}

// "within_combined_std" of `name` in the JSON's agreement object.
bool MethodsAgree(const std::string& json, const std::string& name) {
  const std::string agreement = json.substr(json.find("\"agreement\""));
  const auto at = agreement.find("\"" + name + "\"");
  const auto within = agreement.find("\"within_combined_std\": ", at);
  return at != std::string::npos && within != std::string::npos && agreement.compare(within + 23, 4, "true") == 0;
}

TEST_F(CliIdentify, OutputErrorOnShippedRunsIsWithinToleranceAndAgreesWithEquationError) {
  const std::string json = ShippedOutputErrorJson();
  ASSERT_FALSE(json.empty());
  EXPECT_NE(json.find("\"method\": \"output-error\""), std::string::npos);
  RobotParams<double> t = test::Truth().physical;
  t.load.present = true;
  const std::vector<std::tuple<std::string, double, double>> checks = {
      {"base.effective_mass_kg", EffectiveMass(t), 0.01},
      {"base.effective_yaw_inertia_kgm2", EffectiveYawInertia(t), 0.03},
      {"tire.rolling_coefficient", t.tire.rolling_coefficient, 0.05},
      {"load.mass_kg", t.load.mass_kg, 0.10},
      {"base.load_pendulum_frequency_radps", LoadPendulumFrequency(t), 0.01}};
  for (const auto& [name, truth, tol] : checks) EXPECT_NEAR(JsonNumber(json, name, "value") / truth, 1.0, tol) << name;
  for (const char* name : {"base.effective_mass_kg", "tire.rolling_coefficient", "load.mass_kg"})
    EXPECT_TRUE(MethodsAgree(json, name)) << name << ": the methods disagree";
}

// The yaw inertia: with least squares alone the equation error leaned with the closed loop (-0.94 %
// +- 1.18 % against the output error's +1.02 % +- 1.21 %: -1.16 combined sigma); with the
// instrumental-variables refinement of the default config, measured: EE +0.26 % +- 1.59 %, OE
// +1.02 %, +0.38 combined sigma.
TEST_F(CliIdentify, OutputErrorOnShippedRunsAgreesOnTheYawInertia) {
  const std::string json = ShippedOutputErrorJson();
  ASSERT_FALSE(json.empty());
  EXPECT_TRUE(MethodsAgree(json, "base.effective_yaw_inertia_kgm2")) << "the methods disagree";
}

// The swing. Least squares with the three-point Numerov residual left the pendulum frequency
// -0.051 % +- 0.020 % (-2.5 combined sigma against the output error's +0.000 % +- 0.001 %): the
// stencil's truncation and the swing encoder's quantization on both sides of the equation. With
// the delta^4 term and the simulated-swing instruments, measured: first moment EE -0.011 % +-
// 0.039 %, pendulum frequency EE -0.006 % +- 0.019 %, OE +0.000 %: -0.3 combined sigma.
TEST_F(CliIdentify, OutputErrorOnShippedRunsAgreesOnTheSwing) {
  const std::string json = ShippedOutputErrorJson();
  ASSERT_FALSE(json.empty());
  for (const char* name : {"base.load_pendulum_frequency_radps", "base.load_first_moment_kgm"})
    EXPECT_TRUE(MethodsAgree(json, name)) << name << ": the methods disagree";
}

}  // namespace
}  // namespace wmrid
