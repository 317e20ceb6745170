#include "wmrid/datasets/params_io.hpp"

#include <cmath>
#include <filesystem>
#include <cstring>
#include <random>

#include <opencv2/core.hpp>

#include "test_util.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid {
namespace {

using test::ExpectInputError;
using test::ScratchDir;

const std::string kYaml = "tests/data/datasets/params_complete.yaml";
const std::string kJson = "tests/data/datasets/params_complete.json";
const std::string kOverlay = "tests/data/datasets/calibration_overlay.yaml";
const std::string kOldYaml = "tests/data/datasets/params_old_schema.yaml";
const std::string kOldJson = "tests/data/datasets/params_old_schema.json";
const std::string kOldOverlay = "tests/data/datasets/calibration_overlay_old_schema.yaml";

// Every number of a config, in schema order.
std::vector<double> Flatten(const RobotConfig& c) {
  std::vector<double> v;
  const auto add = [&](const char*, const double* x, int n, Domain) { v.insert(v.end(), x, x + n); };
  ForEachPhysical(c.physical, add);
  ForEachConfig(c, add);
  return v;
}

void ExpectSameBits(const RobotConfig& a, const RobotConfig& b) {
  EXPECT_EQ(a.robot, b.robot);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.physical.load.present, b.physical.load.present);
  const std::vector<double> x = Flatten(a), y = Flatten(b);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(std::memcmp(&x[i], &y[i], sizeof(double)), 0) << i << ": " << x[i] << " vs " << y[i];
  }
}

// A config with random values spread over each key's domain and over many magnitudes, so that
// the round trip sees full 53-bit mantissas, tiny and huge exponents and a negative zero.
RobotConfig RandomConfig(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  RobotConfig c;
  c.robot = "concic3";
  c.description = "random \"quoted\" \\ text,\n\tcaf\xC3\xA9: 1 # not a comment";
  c.physical.load.present = seed % 2 == 1;
  const auto fill = [&](const char*, double* v, int n, Domain d) {
    for (int j = 0; j < n; ++j) {
      if (std::isinf(d.lower) && std::isinf(d.upper)) {
        v[j] = std::ldexp(u(rng) - 0.5, static_cast<int>(u(rng) * 200) - 100);
      } else {
        v[j] = d.lower + (d.upper - d.lower) * std::pow(u(rng), 8);
      }
    }
  };
  ForEachPhysical(c.physical, fill);
  ForEachConfig(c, fill);
  c.physical.left.noload_forward_A[1] = -0.0;
  c.physical.right.noload_reverse_A[2] = 5e-324;
  c.physical.left.continuous_current_A = c.physical.left.peak_current_A;
  c.physical.right.peak_current_A = 25.000000000000004;
  c.physical.right.continuous_current_A = c.physical.right.peak_current_A / 3;
  c.sensors.wheel_encoder_lines = 1024;  // integral values must stay doubles too
  c.physical.body.mass_kg = 99999.99999999999;
  // The description's checks (FindProblem): a wheel centre below G, castors with a trail.
  c.physical.geometry.centre_height_m = c.physical.geometry.wheel_radius_m + c.physical.geometry.centre_height_m;
  c.physical.geometry.castor_trail_m = 1e-3 + c.physical.geometry.castor_trail_m;
  return c;
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "fixture lacks '" << from << "'";
    return text;
  }
  return text.replace(at, from.size(), to);
}

TEST(Params, ReadsHandWrittenYamlWithoutDirective) {
  ParamStd std;
  const RobotConfig c = ReadParams(kYaml, &std);
  EXPECT_EQ(c.robot, "concic3");
  EXPECT_EQ(c.description, "datasets test fixture");
  EXPECT_EQ(c.physical.geometry.wheel_radius_m, 0.075);
  EXPECT_EQ(c.physical.geometry.castor_trail_m, 0.03);
  EXPECT_EQ(c.physical.body.yaw_inertia_kgm2, 29.41);
  EXPECT_TRUE(c.physical.load.present);
  EXPECT_EQ(c.physical.load.mass_kg, 20.0);
  EXPECT_EQ(c.physical.load.inertia_kgm2[2], 0.01);
  EXPECT_EQ(c.physical.left.noload_forward_A[2], -0.0004);
  EXPECT_EQ(c.physical.right.amplifier_offset_A, -0.01);
  EXPECT_EQ(c.sensors.wheel_encoder_lines, 1024.0);
  EXPECT_EQ(c.control.period_s, 0.1);
  ASSERT_EQ(std.std.size(), 2u);
  EXPECT_EQ(std.std.at("body.mass_kg"), std::vector<double>{0.15});
  EXPECT_EQ(std.std.at("load.inertia_kgm2"), (std::vector<double>{0.001, 0.002, 0.003}));
}

TEST(Params, JsonAndYamlFixturesAgree) {
  ParamStd sy, sj;
  const RobotConfig y = ReadParams(kYaml, &sy);
  const RobotConfig j = ReadParams(kJson, &sj);
  ExpectSameBits(y, j);
  EXPECT_EQ(sy.std, sj.std);
}

TEST(Params, RoundTripIsBitExact) {
  ScratchDir dir;
  for (const std::string ext : {"yaml", "yml", "json"}) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const RobotConfig c = RandomConfig(seed);
      std::string why;
      ASSERT_TRUE(c.physical.IsValid(&why)) << why;
      ParamStd std;
      std.std["geometry.wheel_radius_m"] = {1.0 / 3};
      std.std["load.inertia_kgm2"] = {0.0, 1e-300, 12345678901234.5};
      const std::string p = dir.File("p." + ext);
      WriteParams(p, c, &std);
      ParamStd back_std;
      const RobotConfig back = ReadParams(p, &back_std);
      ExpectSameBits(c, back);
      EXPECT_EQ(back_std.std, std.std);
      EXPECT_EQ(FormatParams(back, ext, &back_std), test::ReadAll(p)) << ext;
    }
  }
}

TEST(Params, OutputIsReadableByPlainFileStorageToo) {
  // The writer emits the %YAML:1.0 directive OpenCV needs; reading it back needs no rewriting.
  const std::string text = FormatParams(ReadParams(kYaml), "yaml");
  EXPECT_EQ(text.rfind("%YAML:1.0\n---\n", 0), 0u);
  EXPECT_NE(text.find("\n  present: true\n"), std::string::npos);
  EXPECT_NE(text.find("\n  wheel_encoder_lines: 1024.0\n"), std::string::npos);
  ScratchDir dir;
  for (const std::string ext : {"yaml", "json"}) {
    const std::string p = dir.File("p." + ext);
    WriteParams(p, ReadParams(kYaml), nullptr);
    cv::FileStorage fs(p, cv::FileStorage::READ);
    ASSERT_TRUE(fs.isOpened()) << ext;
    EXPECT_EQ(static_cast<double>(fs["wheels"]["front"]["radius_m"]), 0.075) << ext;
    EXPECT_EQ(static_cast<double>(fs["wheels"]["right"]["position_m"][1]), -0.25) << ext;
    EXPECT_EQ(static_cast<double>(fs["drives"]["left"]["noload_current_A"]["forward"][2]), -0.0004) << ext;
    EXPECT_EQ(static_cast<std::string>(fs["robot"]), "concic3") << ext;
  }
}

TEST(Params, PartialFileAndOverlay) {
  ScratchDir dir;
  RobotConfig base = ReadParams(kYaml);
  RobotConfig fitted = base;
  fitted.physical.left.amplifier_gain_A_per_V = 2.6123456789012345;
  fitted.physical.tire.rolling_coefficient = 0.031;
  fitted.description = "should not travel";
  ParamStd std;
  std.std["drive.left.amplifier.gain_A_per_V"] = {0.004};
  std.std["body.mass_kg"] = {1.0};  // not among the written keys: left out
  const std::vector<std::string> keys = {"drive.left.amplifier.gain_A_per_V", "tire.rolling_coefficient"};
  for (const std::string ext : {"yaml", "json"}) {
    const std::string p = dir.File("fit." + ext);
    WriteParams(p, fitted, &std, &keys);
    // A partial file is not a complete one.
    ExpectInputError([&] { ReadParams(p); }, {p, 0, 0, "body", "missing"});
    RobotConfig c = base;
    ParamStd out;
    out.std["body.yaw_inertia_kgm2"] = {0.5};
    ApplyParamOverlay(p, c, &out);
    EXPECT_EQ(c.physical.left.amplifier_gain_A_per_V, fitted.physical.left.amplifier_gain_A_per_V);
    EXPECT_EQ(c.physical.tire.rolling_coefficient, 0.031);
    EXPECT_EQ(c.description, base.description);
    c.physical.left.amplifier_gain_A_per_V = base.physical.left.amplifier_gain_A_per_V;
    c.physical.tire.rolling_coefficient = base.physical.tire.rolling_coefficient;
    ExpectSameBits(c, base);
    EXPECT_EQ(out.std.size(), 2u);
    EXPECT_EQ(out.std.at("drive.left.amplifier.gain_A_per_V"), std::vector<double>{0.004});
    EXPECT_EQ(out.std.count("body.mass_kg"), 0u);
  }
}

TEST(Params, OverlayFixture) {
  RobotConfig c = ReadParams(kYaml);
  ParamStd std;
  ApplyParamOverlay(kOverlay, c, &std);
  EXPECT_EQ(c.physical.left.amplifier_gain_A_per_V, 2.61);
  EXPECT_EQ(c.physical.left.amplifier_offset_A, -0.035);
  EXPECT_EQ(c.physical.right.amplifier_gain_A_per_V, 2.48);
  EXPECT_EQ(std.std.at("drive.left.amplifier.offset_A"), std::vector<double>{0.002});
}

TEST(Params, OverlayIsRevalidatedAndAtomic) {
  ScratchDir dir;
  const RobotConfig base = ReadParams(kYaml);
  RobotConfig c = base;
  const std::string p = dir.Write("o.yaml", "drives:\n  right:\n    amplifier:\n      continuous_current_A: 30\n");
  ExpectInputError([&] { ApplyParamOverlay(p, c); },
                   {p, 0, 0, "drives.right.amplifier.continuous_current_A", "exceeds the peak current 25"});
  ExpectSameBits(c, base);
  const std::string q = dir.Write("u.yaml", "tire: {rolling_coefficient: 0.02, grip: 1}\n");
  ExpectInputError([&] { ApplyParamOverlay(q, c); }, {q, 0, 0, "tire.grip", "unknown key"});
  ExpectSameBits(c, base);
  // A unit's value is shared between units by the CONCIC III model: only in a complete file.
  const std::string w = dir.Write("w.yaml", "wheels:\n  left:\n    mass_kg: 3.0\n");
  ExpectInputError([&] { ApplyParamOverlay(w, c); }, {w, 0, 0, "wheels.left.mass_kg", "shares it between units"});
  const std::string h = dir.Write("h.yaml", "body:\n  centre_height_m: 0.4\n");
  ApplyParamOverlay(h, c);
  EXPECT_EQ(c.physical.geometry.centre_height_m, 0.4);
}

TEST(Params, Extension) {
  ScratchDir dir;
  const std::string p = dir.Write("p.txt", test::ReadAll(kYaml));
  ExpectInputError([&] { ReadParams(p); }, {p, 0, 0, "", "unsupported parameter file extension 'txt'"});
  const std::string q = dir.Write("noext", test::ReadAll(kYaml));
  ExpectInputError([&] { ReadParams(q); }, {q, 0, 0, "", "unsupported parameter file extension"});
  ExpectInputError([&] { WriteParams(dir.File("out.xml"), ReadParams(kYaml)); },
                   {dir.File("out.xml"), 0, 0, "", "unsupported"});
  EXPECT_EQ(ReadParams(dir.Write("P.YAML", test::ReadAll(kYaml))).robot, "concic3");
}

TEST(Params, UnreadableEmptyAndMalformedFiles) {
  ScratchDir dir;
  const std::string missing = dir.File("none.yaml");
  ExpectInputError([&] { ReadParams(missing); }, {missing, 0, 0, "", "cannot read"});
  for (const std::string content : {"", "\n  \n", "\xEF\xBB\xBF"}) {
    const std::string e = dir.Write("e.yaml", content);
    ExpectInputError([&] { ReadParams(e); }, {e, 0, 0, "", "empty file"});
  }
  // Lines are those of the file as written, without the directive the reader adds.
  const std::string y = dir.Write("bad.yaml", "robot: \"concic3\"\nbody:\n  mass_kg: 0.1\n yaw_inertia_kgm2: 2\n");
  ExpectInputError([&] { ReadParams(y); }, {y, 4, 0, "", "malformed YAML"});
  const std::string y2 = dir.Write("bad2.yaml", "%YAML:1.0\n---\nrobot: [1, 2\n");
  ExpectInputError([&] { ReadParams(y2); }, {y2, 3, 0, "", "malformed YAML: Missing , between the elements"});
  const std::string j = dir.Write("bad.json", "{\n  \"robot\": \"concic3\",\n  \"body\": {\"mass_kg\" 0.1}\n}\n");
  ExpectInputError([&] { ReadParams(j); }, {j, 3, 0, "", "malformed JSON"});
  const std::string j2 = dir.Write("arr.json", "\n[1, 2]\n");
  ExpectInputError([&] { ReadParams(j2); }, {j2, 2, 0, "", "expected a JSON object"});
  const std::string j3 = dir.Write("nan.json", "{\"robot\": NaN}");
  ExpectInputError([&] { ReadParams(j3); }, {j3, 1, 0, "", "malformed JSON"});
  const std::string s = dir.Write("seq.yaml", "- 1\n- 2\n");
  ExpectInputError([&] { ReadParams(s); }, {s, 0, 0, "", "top level must be a map"});
}

TEST(Params, NothingIsPrintedOnErrors) {
  ScratchDir dir;
  const std::string y = dir.Write("bad.yaml", "a: [1,\n  b: }\n");
  const std::string j = dir.Write("bad.json", "{\"a\": 1,, }");
  testing::internal::CaptureStderr();
  EXPECT_THROW(ReadParams(y), InputError);
  EXPECT_THROW(ReadParams(j), InputError);
  EXPECT_THROW(ReadParams(dir.File("missing.yaml")), InputError);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(Params, MissingKeys) {
  ScratchDir dir;
  const std::string text = test::ReadAll(kYaml);
  const std::string p = dir.Write("m.yaml", Replace(text, "    radius_m: 0.075\n    mass_kg: 12.1\n", "    mass_kg: 12.1\n"));
  ExpectInputError([&] { ReadParams(p); }, {p, 0, 0, "wheels.left.radius_m", "missing"});
  const std::string q = dir.Write("r.yaml", Replace(text, "robot: \"concic3\"\n", ""));
  ExpectInputError([&] { ReadParams(q); }, {q, 0, 0, "robot", "missing"});
  const std::string l = dir.Write("l.yaml", Replace(text, "  present: true\n", ""));
  ExpectInputError([&] { ReadParams(l); }, {l, 0, 0, "load.present", "missing"});
  // sensors, disturbance and control are optional: DESIGN.md §2's values.
  const std::string c = dir.Write("c.yaml", Replace(text, "control:\n  period_s: 0.1\n", ""));
  EXPECT_EQ(ReadParams(c).control.period_s, ControlParams{}.period_s);
  // description is optional.
  const std::string d = dir.Write("d.yaml", Replace(text, "description: \"datasets test fixture\"\n", ""));
  EXPECT_EQ(ReadParams(d).description, "");
}

TEST(Params, UnknownKeys) {
  ScratchDir dir;
  const std::string text = test::ReadAll(kYaml);
  const std::string p = dir.Write("u.yaml", Replace(text, "    radius_m: 0.075\n", "    radius_m: 0.075\n    radius_mm: 75\n"));
  ExpectInputError([&] { ReadParams(p); }, {p, 0, 0, "wheels.left.radius_mm", "unknown key"});
  const std::string q = dir.Write("t.yaml", text + "colour: \"red\"\n");
  ExpectInputError([&] { ReadParams(q); }, {q, 0, 0, "colour", "unknown key"});
  const std::string r = dir.Write("s.yaml", text + "  robot: \"x\"\n");
  ExpectInputError([&] { ReadParams(r); }, {r, 0, 0, "std.robot", "names no numeric key"});
  const std::string s = dir.Write("d.yaml", Replace(text, "forward: [0.52", "forwards: [1, 2, 3]\n      forward: [0.52"));
  ExpectInputError([&] { ReadParams(s); }, {s, 0, 0, "drives.left.noload_current_A.forwards", "unknown key"});
  const std::string j = dir.Write("u.json", Replace(test::ReadAll(kJson), "\"control\": {", "\"control\": {\"gain\": 2, "));
  ExpectInputError([&] { ReadParams(j); }, {j, 0, 0, "control.gain", "unknown key"});
}

TEST(Params, DuplicateKeys) {
  ScratchDir dir;
  const std::string text = test::ReadAll(kYaml);
  const std::string p = dir.Write("d.yaml", Replace(text, "    mass_kg: 12.1\n", "    mass_kg: 12.1\n    mass_kg: 13\n"));
  ExpectInputError([&] { ReadParams(p); }, {p, 0, 0, "wheels.left.mass_kg", "duplicate key"});
  const std::string j = dir.Write("d.json", Replace(test::ReadAll(kJson), "\"period_s\": 0.1", "\"period_s\": 0.1, \"period_s\": 0.2"));
  ExpectInputError([&] { ReadParams(j); }, {j, 0, 0, "control.period_s", "duplicate key"});
}

TEST(Params, WrongTypesAndLengths) {
  ScratchDir dir;
  const std::string text = test::ReadAll(kYaml);
  struct Case {
    std::string from, to, key, message;
  };
  const Case cases[] = {
      {"mass_kg: 148.5", "mass_kg: heavy", "body.mass_kg", "expected a number, got a string"},
      {"mass_kg: 148.5", "mass_kg: [1, 2]", "body.mass_kg", "expected a number, got a sequence"},
      {"inertia_kgm2: [0.05, 0.05, 0.01]", "inertia_kgm2: 0.05", "load.inertia_kgm2",
       "expected a sequence of 3 numbers, got a number"},
      {"inertia_kgm2: [0.05, 0.05, 0.01]", "inertia_kgm2: [0.05, 0.05]", "load.inertia_kgm2", "got 2 elements"},
      {"inertia_kgm2: [0.05, 0.05, 0.01]", "inertia_kgm2: [0.05, 0.05, 0.01, 1]", "load.inertia_kgm2", "got 4 elements"},
      {"inertia_kgm2: [0.05, 0.05, 0.01]", "inertia_kgm2: [0.05, x, 0.01]", "load.inertia_kgm2", "got a string"},
      {"inertia_kgm2: [0.05, 0.05, 0.01]", "inertia_kgm2: {a: 1}", "load.inertia_kgm2", "got a map"},
      {"robot: \"concic3\"", "robot: 3", "robot", "expected a string, got a number"},
      {"robot: \"concic3\"", "robot: \"\"", "robot", "must not be empty"},
      {"description: \"datasets test fixture\"", "description: [1]", "description", "expected a string"},
      {"control:\n  period_s: 0.1", "control: 0.1", "control", "expected a map, got a number"},
      {"  present: true", "  present: 2", "load.present", "expected 0, 1, true or false"},
      {"  present: true", "  present: yes", "load.present", "expected 0, 1, true or false"},
      {"  present: true", "  present: 1.0", "load.present", "expected 0, 1, true or false"},
      {"std:\n  body:", "std: 1\nx:\n  body:", "std", "expected a map"},
      {"position_m: [0, 0.25]", "position_m: [0, 0.25, 1]", "wheels.left.position_m", "got 3 elements"},
      {"type: drive", "type: wheel", "wheels.left.type", "unknown unit type 'wheel'"},
  };
  for (const Case& k : cases) {
    const std::string p = dir.Write("w.yaml", Replace(text, k.from, k.to));
    ExpectInputError([&] { ReadParams(p); }, {p, 0, 0, k.key, k.message});
  }
}

TEST(Params, NonFiniteAndOutOfDomain) {
  ScratchDir dir;
  const std::string text = test::ReadAll(kYaml);
  struct Case {
    std::string from, to, key, message;
  };
  const Case cases[] = {
      {"radius_m: 0.075", "radius_m: .nan", "wheels.left.radius_m", "value nan is not finite"},
      {"radius_m: 0.075", "radius_m: .inf", "wheels.left.radius_m", "value inf is not finite"},
      {"forward: [0.52,", "forward: [-.inf,", "drives.left.noload_current_A.forward", "element 0: value -inf is not finite"},
      {"radius_m: 0.075", "radius_m: -0.075", "wheels.left.radius_m", "value -0.075 outside its domain [1e-04, 10]"},
      {"[0.05, 0.05, 0.01]", "[0.05, -1, 0.01]", "load.inertia_kgm2", "element 1: value -1 outside its domain [0, 10000]"},
      {"dac_bits: 12", "dac_bits: 32", "sensors.dac_bits", "value 32 outside its domain [1, 24]"},
      {"period_s: 0.1", "period_s: 0", "control.period_s", "outside its domain"},
      {"continuous_current_A: 12.5}", "continuous_current_A: 25.5}", "drives.left.amplifier.continuous_current_A",
       "continuous current exceeds the peak current"},
      {"mass_kg: 0.15", "mass_kg: -0.15", "std.body.mass_kg", "standard deviation -0.15 is not a finite number >= 0"},
      {"mass_kg: 0.15", "mass_kg: .nan", "std.body.mass_kg", "not a finite number"},
      {"[0.001, 0.002, 0.003]", "[0.001, 0.002]", "std.load.inertia_kgm2", "expected a sequence of 3 numbers"},
      // The CONCIC III layout: one wheel radius, the right wheel the left one's mirror.
      {"position_m: [0, -0.25]", "position_m: [0, -0.3]", "wheels.right.position_m", "mirror of wheels.left.position_m"},
  };
  for (const Case& k : cases) {
    const std::string p = dir.Write("d.yaml", Replace(text, k.from, k.to));
    ExpectInputError([&] { ReadParams(p); }, {p, 0, 0, k.key, k.message});
    ParamStd std;
    ExpectInputError([&] { ReadParams(p, &std); }, {p, 0, 0, k.key, k.message});
  }
}

TEST(Params, LoadPresentSpellings) {
  ScratchDir dir;
  const std::string text = test::ReadAll(kYaml);
  EXPECT_FALSE(ReadParams(dir.Write("a.yaml", Replace(text, "present: true", "present: false"))).physical.load.present);
  EXPECT_FALSE(ReadParams(dir.Write("b.yaml", Replace(text, "present: true", "present: 0"))).physical.load.present);
  EXPECT_TRUE(ReadParams(dir.Write("c.yaml", Replace(text, "present: true", "present: 1"))).physical.load.present);
  const std::string json = test::ReadAll(kJson);
  EXPECT_FALSE(ReadParams(dir.Write("d.json", Replace(json, "\"present\": true", "\"present\": false"))).physical.load.present);
  EXPECT_TRUE(ReadParams(dir.Write("e.json", Replace(json, "\"present\": true", "\"present\": 1"))).physical.load.present);
}

TEST(Params, YamlDirectiveAndDocumentMarkerAreOptional) {
  ScratchDir dir;
  const std::string text = test::ReadAll(kYaml);
  const RobotConfig plain = ReadParams(kYaml);
  ExpectSameBits(ReadParams(dir.Write("a.yaml", "%YAML:1.0\n---\n" + text)), plain);
  ExpectSameBits(ReadParams(dir.Write("b.yaml", "---\n" + text)), plain);
  ExpectSameBits(ReadParams(dir.Write("c.yaml", "%YAML 1.2\n---\n" + text)), plain);
  ExpectSameBits(ReadParams(dir.Write("d.yaml", "\xEF\xBB\xBF" + text)), plain);
}

TEST(Params, FormatRejectsBadArguments) {
  const RobotConfig c = ReadParams(kYaml);
  EXPECT_THROW(FormatParams(c, "xml"), std::invalid_argument);
  const std::vector<std::string> unknown = {"geometry.nothing"};  // parameter-set names
  EXPECT_THROW(FormatParams(c, "yaml", nullptr, &unknown), std::invalid_argument);
  ParamStd bad;
  bad.std["load.inertia_kgm2"] = {1.0};
  EXPECT_THROW(FormatParams(c, "yaml", &bad), std::invalid_argument);
  bad.std.clear();
  bad.std["no.such"] = {1.0};
  EXPECT_THROW(FormatParams(c, "json", &bad), std::invalid_argument);
  RobotConfig n = c;
  n.physical.body.mass_kg = std::nan("");
  EXPECT_THROW(FormatParams(n, "json"), std::invalid_argument);
  EXPECT_NO_THROW(FormatParams(c, ".json"));
}

// The old schema: rejected naming the old key and its new name; converted value for value.
TEST(Params, OldSchemaIsNamedAndConvertedValueForValue) {
  ExpectInputError([] { ReadParams(kOldYaml); }, {kOldYaml, 0, 0, "geometry.wheel_radius_m", "'wheels.left.radius_m'"});
  ExpectInputError([] { ReadParams(kOldJson); }, {kOldJson, 0, 0, "geometry.wheel_radius_m", "convert-params"});
  RobotConfig c = ReadParams(kYaml);
  ExpectInputError([&] { ApplyParamOverlay(kOldOverlay, c); },
                   {kOldOverlay, 0, 0, "drive.left.amplifier.gain_A_per_V", "is now 'drives.left.amplifier.gain_A_per_V'"});
  ScratchDir dir;
  for (const std::string& old : {kOldYaml, kOldJson}) {
    for (const std::string ext : {"yaml", "json"}) {
      const std::string out = dir.File("converted." + ext);
      ConvertOldSchemaParams(old, out);
      ParamStd got_std, want_std;
      ExpectSameBits(ReadParams(out, &got_std), ReadParams(kYaml, &want_std));
      EXPECT_EQ(got_std.std, want_std.std);
      EXPECT_EQ(ReadOldSchemaParams(old).physical.geometry.half_track_m, 0.25);
    }
  }
  // The old schema lets through a castor without trail, which no description has.
  const std::string zero = dir.Write("zero.yaml", Replace(test::ReadAll(kOldYaml), "castor_trail_m: 0.03", "castor_trail_m: 0"));
  ExpectInputError([&] { ConvertOldSchemaParams(zero, dir.File("z.yaml")); }, {zero, 0, 0, "wheels.front.offset_m", "cannot be converted"});
  EXPECT_FALSE(std::filesystem::exists(dir.File("z.yaml")));
}

TEST(Params, SchemaMatchesTheTables) {
  const std::vector<ParamKey> keys = ParamSchema();
  ASSERT_FALSE(keys.empty());
  EXPECT_EQ(keys.front().name, "geometry.wheel_radius_m");
  EXPECT_EQ(keys.back().name, "control.period_s");
  std::size_t n = 0;
  for (const auto& k : keys) n += static_cast<std::size_t>(k.count);
  EXPECT_EQ(n, Flatten(ReadParams(kYaml)).size());
}

}  // namespace
}  // namespace wmrid
