#include "fuzz_inputs.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "wmrid/calibration/amplifier.hpp"
#include "wmrid/calibration/noload.hpp"
#include "wmrid/control/trajectory.hpp"
#include "wmrid/datasets/cdr.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/import.hpp"
#include "wmrid/datasets/mcap.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/identification/identify.hpp"
#include "wmrid/models/robot/assembly.hpp"

namespace wmrid::fuzz {
namespace {

namespace fs = std::filesystem;

// A property of an accepted input that does not hold. Deliberately not an invalid_argument.
struct Violation : std::logic_error {
  using std::logic_error::logic_error;
};

// This process's scratch folder (readers that only take a path get their bytes through it);
// /dev/shm when there is one, so the fuzzers do not wear the disk.
const fs::path& ScratchDir() {
  static const fs::path dir = [] {
    std::error_code ec;
    fs::path base = fs::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0
                        ? fs::path("/dev/shm")
                        : fs::temp_directory_path();
    fs::path d = base / ("wmrid_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] { std::error_code e; fs::remove_all(ScratchDir(), e); });
    return d;
  }();
  return dir;
}

// Writes the bytes to <scratch>/<stem><ext> and returns the path.
std::string WriteTemp(std::string_view bytes, const std::string& stem, const std::string& ext) {
  const std::string path = (ScratchDir() / (stem + ext)).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Violation("cannot write the scratch file " + path);
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !ok) throw Violation("cannot write the scratch file " + path);
  return path;
}

// What the writer gives for an accepted object must be accepted again and give the same text:
// a reader that takes what its writer cannot reproduce would lose data on the next save.
template <typename Format, typename Reread>
void CheckRoundTrip(const char* what, Format format, Reread reread) {
  std::string first;
  try {
    first = format();
  } catch (const std::invalid_argument& e) {
    throw Violation(std::string(what) + ": the reader accepted it but the writer refuses it: " + e.what());
  }
  std::string second;
  try {
    second = reread(first);
  } catch (const InputError& e) {
    throw Violation(std::string(what) + ": the writer's output does not read back: " + e.what());
  }
  if (first != second) throw Violation(std::string(what) + ": a re-read changes the file");
}

void CheckFinite(const char* what, double v) {
  if (!std::isfinite(v)) throw Violation(std::string(what) + " is not finite in an accepted object");
}

// ---- CSV tables (in memory) ----

CsvReadOptions CsvOptions() {
  CsvReadOptions o;
  o.text_columns = {"branch"};  // the one text column of the formats (amplifier calibration)
  o.min_rows = 0;
  return o;
}

void OneCsv(std::string_view bytes) {
  const CsvTable t = ParseCsv("fuzz.csv", bytes, CsvOptions());
  for (const auto& [name, col] : t.numbers) {
    for (double v : col) CheckFinite(name.c_str(), v);
  }
  CheckRoundTrip("csv", [&] { return FormatCsv(t); },
                 [](const std::string& s) { return FormatCsv(ParseCsv("fuzz.csv", s, CsvOptions())); });
}

// ---- run logs (file only) ----

void OneRunLog(std::string_view bytes) {
  const RunLog log = ReadRunLog(WriteTemp(bytes, "run", ".csv"));
  CheckFinite("control_period_s", log.control_period_s);
  CheckRoundTrip("run log", [&] { return FormatRunLog(log); },
                 [](const std::string& s) { return FormatRunLog(ReadRunLog(WriteTemp(s, "run_again", ".csv"))); });
}

// ---- parameter files (file only): complete files and overlays ----

const RobotConfig& BaseConfig() {
#ifdef WMRID_SOURCE_DIR
  static const RobotConfig base = ReadParams(std::string(WMRID_SOURCE_DIR) + "/datasets/concic3/nominal.yaml");
#else
  static const RobotConfig base = ReadParams("datasets/concic3/nominal.yaml");
#endif
  return base;
}

void OneParams(std::string_view bytes, const std::string& ext) {
  const RobotConfig& base = BaseConfig();
  const std::string path = WriteTemp(bytes, "params", ext);
  const auto reread = [&](const std::string& s) { return FormatParams(ReadParams(WriteTemp(s, "params_again", ext)), ext); };
  // An overlay over the nominal set: the same parser, with keys optional.
  try {
    RobotConfig c = base;
    ParamStd std_out;
    ApplyParamOverlay(path, c, &std_out);
    CheckRoundTrip("params overlay", [&] { return FormatParams(c, ext); }, reread);
  } catch (const InputError&) {
  } catch (const std::invalid_argument&) {
  }
  // The old schema's reader (wmrid convert-params): what it accepts converts to a file the
  // reader takes back, unless the description's checks refuse the robot.
  try {
    ParamStd old_std;
    const RobotConfig old = ReadOldSchemaParams(path, &old_std);
    robot::DescriptionProblem prob;
    if (!robot::FindProblem(DescriptionFileOf(old, &old_std).model, &prob)) {
      CheckRoundTrip("params old schema", [&] { return FormatParams(old, ext); }, reread);
    }
  } catch (const InputError&) {
  }
  ParamStd std_out;
  const RobotConfig c = ReadParams(path, &std_out);
  CheckRoundTrip("params", [&] { return FormatParams(c, ext); }, reread);
}

void OneParamsYaml(std::string_view bytes) { OneParams(bytes, ".yaml"); }
void OneParamsJson(std::string_view bytes) { OneParams(bytes, ".json"); }

// ---- trajectory specs (file only) and presets ----

// An accepted trajectory must evaluate to finite states. Sampling is bounded: a spec may
// legitimately ask for hours, and the table would then be large, not wrong.
void CheckTrajectory(const Trajectory& tr) {
  CheckFinite("duration_s", tr.duration_s());
  CheckFinite("path_length_m", tr.path_length_m());
  const double T = tr.duration_s();
  for (double t : {-1.0, 0.0, 0.25 * T, 0.5 * T, 0.999 * T, T, T + 1.0}) {
    const DesiredState s = Evaluate(tr, t);
    for (double v : {s.s_m, s.psi_rad, s.u1_mps, s.u6_radps, s.du1_mps2, s.du6_radps2, s.x_m, s.y_m}) {
      CheckFinite("a desired state", v);
    }
  }
  if (T / 0.1 < 2000) {
    const TrajectoryTable table = Sample(tr, 0.075, 0.25, 0.1);
    if (table.size() == 0) throw Violation("an accepted trajectory samples to an empty table");
  }
}

void OneTrajectory(std::string_view bytes, const std::string& ext) {
  CheckTrajectory(ReadTrajectorySpec(WriteTemp(bytes, "spec", ext)));
}
void OneTrajectoryYaml(std::string_view bytes) { OneTrajectory(bytes, ".yaml"); }
void OneTrajectoryJson(std::string_view bytes) { OneTrajectory(bytes, ".json"); }

void OnePreset(std::string_view bytes) { CheckTrajectory(MakePreset(std::string(bytes))); }

// ---- calibration bench files (file only) ----

template <typename V>
void CheckSameSize(const char* what, const V& v, std::size_t n, bool optional) {
  if (v.size() != n && !(optional && v.empty())) throw Violation(std::string(what) + " has another length");
}

void OneAmplifier(std::string_view bytes) {
  const calibration::AmplifierData d = calibration::ReadAmplifierData(WriteTemp(bytes, "amp", ".csv"));
  const std::size_t n = d.dac_V.size();
  CheckSameSize("current_A", d.current_A, n, false);
  CheckSameSize("line", d.line, n, false);
  CheckSameSize("pin9_V", d.pin9_V, n, true);
  CheckSameSize("pin8_V", d.pin8_V, n, true);
  CheckSameSize("branch", d.branch, n, true);
  for (std::size_t i = 0; i < n; ++i) {
    CheckFinite("dac_V", d.dac_V[i]);
    CheckFinite("current_A", d.current_A[i]);
  }
  calibration::AmplifierDrive(d, calibration::Concic3Drives());
}

void OneNoload(std::string_view bytes) {
  const std::string path = WriteTemp(bytes, "noload", ".csv");
  try {
    calibration::ReadNoloadData(path, 0.602, 9.9);  // R_a and gear given: metadata optional
  } catch (const InputError&) {
  }
  const calibration::NoloadData d = calibration::ReadNoloadData(path);
  const std::size_t n = d.voltage_V.size();
  CheckSameSize("current_A", d.current_A, n, false);
  CheckSameSize("wheel_speed_radps", d.wheel_speed_radps, n, false);
  CheckSameSize("wheel_speed_err_radps", d.wheel_speed_err_radps, n, true);
  CheckSameSize("line", d.line, n, false);
  CheckFinite("armature_resistance_ohm", d.armature_resistance_ohm);
  CheckFinite("gear_ratio", d.gear_ratio);
  calibration::NoloadDrive(d, calibration::Concic3Drives());
}

// ---- identification configs (file only) ----

// An accepted config names known parameters once each, gives every prior its mean and a positive
// std, and holds finite numbers only: the estimators take it as it is.
void CheckIdentifyConfig(const id::IdentifyConfig& c) {
  if (c.parameters.empty()) throw Violation("an accepted config lists no parameter");
  for (std::size_t i = 0; i < c.parameters.size(); ++i) {
    const id::ParamSpec& s = c.parameters[i];
    if (!id::IsKnownName(s.name)) throw Violation("an accepted config names the unknown parameter '" + s.name + "'");
    for (std::size_t j = 0; j < i; ++j) {
      if (c.parameters[j].name == s.name) throw Violation("an accepted config lists '" + s.name + "' twice");
    }
    if (s.value) CheckFinite("a parameter value", *s.value);
    if (s.status == id::ParamStatus::kPrior && (!s.value || !(s.prior_std > 0) || !std::isfinite(s.prior_std))) {
      throw Violation("an accepted prior on '" + s.name + "' lacks its value or a positive std");
    }
  }
  for (double v : {c.robust_scale, c.min_contact_speed_mps, c.max_relative_std, c.weak_relative_std,
                   c.solver.function_tolerance, c.solver.gradient_tolerance, c.solver.parameter_tolerance,
                   c.output_error.continuity_angle_std_rad, c.output_error.continuity_rate_std_radps}) {
    CheckFinite("a config number", v);
  }
  if (c.robust_loss != id::RobustLoss::kNone && c.chunk_samples != 1) {
    throw Violation("a robust loss with residual blocks of several samples");
  }
}

// The reader takes the format from the extension, so every input goes through both parsers.
void OneIdentifyConfig(std::string_view bytes) {
  try {
    CheckIdentifyConfig(id::ReadIdentifyConfig(WriteTemp(bytes, "identify", ".json")));
  } catch (const InputError&) {
  } catch (const std::invalid_argument&) {
  }
  CheckIdentifyConfig(id::ReadIdentifyConfig(WriteTemp(bytes, "identify", ".yaml")));
}


// ---- import mapping files (file only) ----

// An accepted mapping has a positive period, finite non-zero factors, and a column for every
// channel: the importer takes it as it is.
void OneImportMapping(std::string_view bytes) {
  const ImportMapping m = ReadImportMapping(WriteTemp(bytes, "mapping", ".yaml"));
  if (!(m.period_s > 0) || !std::isfinite(m.period_s)) throw Violation("an accepted mapping has no positive period");
  const auto check = [](const ImportChannel& c) {
    if (!std::isfinite(c.factor) || c.factor == 0) throw Violation("an accepted channel has a zero or non-finite factor");
    if (c.column.empty()) throw Violation("an accepted channel feeds no column");
  };
  for (const auto& f : m.files) {
    for (const auto& c : f.channels) check(c);
  }
  for (const auto& t : m.topics) {
    for (const auto& c : t.channels) check(c);
  }
}

// ---- CDR messages (in memory): the first byte picks the type, the rest is the buffer ----

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// A decoded message re-encodes to a buffer that decodes to the same values (to the bit).
void OneCdr(std::string_view bytes) {
  if (bytes.empty()) return;
  static const char* const kTypes[] = {"sensor_msgs/msg/JointState", "geometry_msgs/msg/Twist",
                                       "geometry_msgs/msg/TwistStamped", "nav_msgs/msg/Odometry", "sensor_msgs/msg/Imu"};
  const char* type = kTypes[static_cast<unsigned char>(bytes[0]) % 5];
  const std::string_view cdr = bytes.substr(1);
  try {
    if (std::strcmp(type, kTypes[0]) == 0) {
      const JointStateMsg m = DecodeJointState(cdr);
      const JointStateMsg back = DecodeJointState(EncodeJointState(m, cdr.size() > 1 && cdr[1] == 1));
      if (back.name != m.name || back.frame_id != m.frame_id || !SameBits(back.position, m.position) ||
          !SameBits(back.velocity, m.velocity) || !SameBits(back.effort, m.effort)) {
        throw Violation("a JointState changes when re-encoded");
      }
    } else {
      const FlatMsg m = DecodeFlat(type, cdr);
      const FlatMsg back = DecodeFlat(type, EncodeFlat(type, m));
      for (const auto& [k, v] : m.fields) {
        const double w = back.fields.at(k);
        if (std::memcmp(&v, &w, sizeof v) != 0) throw Violation(std::string(type) + " field " + k + " changes when re-encoded");
      }
    }
  } catch (const CdrError& e) {
    throw std::invalid_argument(e.what());  // the reported error of this reader
  }
}

// ---- MCAP files (in memory) ----

void OneMcap(std::string_view bytes) {
  const McapContent c = ReadMcap("fuzz.mcap", std::string(bytes));
  for (const auto& m : c.messages) {
    if (!c.Channel(m.channel_id)) throw Violation("an accepted MCAP message names an unknown channel");
  }
}

// ---- robot descriptions (file only) ----

// An accepted description must assemble, and its model at rest must be sound: a finite,
// symmetric mass matrix with a positive diagonal on the independent speeds, finite forward
// dynamics under zero current, and vertical wheel loads that carry the weight.
void OneRobot(std::string_view bytes, const std::string& ext) {
  const RobotFile f = ReadRobotDescription(WriteTemp(bytes, "robot", ext));
  // What the reader accepts, the writer writes and the reader takes back as the same text.
  CheckRoundTrip("robot description", [&] { return FormatRobotDescription(f, ext.substr(1)); },
                 [&](const std::string& s) {
                   return FormatRobotDescription(ReadRobotDescription(WriteTemp(s, "robot_again", ext)), ext.substr(1));
                 });
  robot::RobotModel<double> m;
  try {
    m = robot::Assemble(f.model);
  } catch (const std::invalid_argument& e) {
    throw Violation(std::string("an accepted description does not assemble: ") + e.what());
  }
  const robot::Configuration<double> q;
  const robot::Vec4<double> u = robot::Vec4<double>::Zero();
  const robot::Mat4<double> M = robot::MassMatrix(m, q);
  const double scale = M.cwiseAbs().maxCoeff();
  CheckFinite("the mass matrix", scale);
  for (int i = 0; i < m.n; ++i) {
    if (!(M(i, i) > 0)) throw Violation("the mass matrix has a non-positive diagonal entry");
    for (int j = 0; j < m.n; ++j) {
      if (std::abs(M(i, j) - M(j, i)) > 1e-9 * scale) throw Violation("the mass matrix is not symmetric");
    }
  }
  const robot::Vec4<double> ud = robot::ForwardDynamics(m, q, u, robot::MotorInput<double>());
  for (int j = 0; j < m.n; ++j) CheckFinite("forward dynamics at rest", ud[j]);
  robot::detail::Eval<double> e;
  robot::detail::Evaluate(m, q, u, e);
  const robot::Loads<double> loads = robot::WheelLoads(m, q, u, robot::Vec4<double>(robot::Vec4<double>::Zero()));
  double vertical = 0;
  for (int c = 0; c < m.n_units; ++c) vertical += loads.unit[c].vertical_N;
  CheckFinite("the vertical wheel loads", vertical);
  if (std::abs(vertical - e.weight) > 1e-6 * std::abs(e.weight)) {
    throw Violation("the vertical wheel loads at rest do not carry the weight");
  }
}
void OneRobotYaml(std::string_view bytes) { OneRobot(bytes, ".yaml"); }
void OneRobotJson(std::string_view bytes) { OneRobot(bytes, ".json"); }

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {
      {"csv", &OneCsv},
      {"run_log", &OneRunLog},
      {"params_yaml", &OneParamsYaml},
      {"params_json", &OneParamsJson},
      {"trajectory_yaml", &OneTrajectoryYaml},
      {"trajectory_json", &OneTrajectoryJson},
      {"preset", &OnePreset},
      {"amplifier", &OneAmplifier},
      {"noload", &OneNoload},
      {"identify_config", &OneIdentifyConfig},
      {"import_mapping", &OneImportMapping},
      {"cdr", &OneCdr},
      {"mcap", &OneMcap},
      {"robot_yaml", &OneRobotYaml},
      {"robot_json", &OneRobotJson},
  };
  return targets;
}

const Target* FindTarget(std::string_view name) {
  for (const Target& t : Targets()) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

std::string RunOne(const Target& target, std::string_view bytes) {
  try {
    target.one(bytes);
  } catch (const InputError&) {
  } catch (const std::invalid_argument&) {
  } catch (const Violation& e) {
    return std::string("property violated: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("unexpected exception ") + typeid(e).name() + ": " + e.what();
  } catch (...) {
    return "unexpected exception of a non-std type";
  }
  return "";
}

}  // namespace wmrid::fuzz
