// The wmrid Python module: the library's entry points with numpy arrays and dicts. Each job's
// result is the dict of the JSON its command prints (the same serialiser), so a script and the
// command line see the same fields and the same numbers. Files are read through datasets/ exactly
// as the command line reads them; errors raise wmrid.InputError (a ValueError: the message names
// the file, line, column or key), wmrid.NoUsableResult (a RuntimeError) or ValueError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include <filesystem>

#include "wmrid/calibration/calibrate.hpp"
#include "wmrid/control/output.hpp"
#include "wmrid/identification/json.hpp"
#include "wmrid/identification/pipeline.hpp"
#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/json.hpp"
#include "wmrid/datasets/params_io.hpp"
#include "wmrid/datasets/robot_description.hpp"
#include "wmrid/datasets/run_log.hpp"
#include "wmrid/models/robot/assembly.hpp"

namespace py = pybind11;

namespace wmrid::python {
namespace {

py::object ToPython(const Json& j) { return py::module_::import("json").attr("loads")(DumpJson(j)); }

py::array_t<double> Array(const std::vector<double>& v) { return py::array_t<double>(v.size(), v.data()); }

// A run log as a dict: its metadata and every column it has, as numpy arrays.
py::dict RunLogDict(const RunLog& log) {
  py::dict d;
  d["path"] = log.path;
  d["robot"] = log.robot;
  d["trajectory"] = log.trajectory;
  d["controller"] = log.controller;
  d["synthetic"] = log.synthetic_note;
  d["control_period_s"] = log.control_period_s;
  d["seed"] = log.seed;
  d["load_present"] = log.load_present;
  py::dict meta;
  for (const auto& [k, v] : log.extra_metadata) meta[py::str(k)] = v;
  d["metadata"] = meta;
  py::dict columns;
  const std::pair<const char*, const std::vector<double>*> all[] = {
      {"t_s", &log.t_s},
      {"wheel_left_rad", &log.wheel_left_rad},
      {"wheel_right_rad", &log.wheel_right_rad},
      {"dac_left_V", &log.dac_left_V},
      {"dac_right_V", &log.dac_right_V},
      {"current_left_A", &log.current_left_A},
      {"current_right_A", &log.current_right_A},
      {"swing_rad", &log.swing_rad},
      {"s_d_m", &log.s_d_m},
      {"psi_d_rad", &log.psi_d_rad},
      {"u1_d_mps", &log.u1_d_mps},
      {"u6_d_radps", &log.u6_d_radps}};
  for (const auto& [name, column] : all)
    if (!column->empty()) columns[name] = Array(*column);
  d["columns"] = columns;
  return d;
}

RobotConfig ReadWithCalibration(const std::string& params, const std::optional<std::string>& calibration) {
  RobotConfig c = ReadParams(params);
  if (calibration) ApplyParamOverlay(*calibration, c);
  return c;
}

py::dict Trajectory(const std::string& trajectory, const std::optional<std::string>& params,
                    const std::optional<std::string>& calibration, std::optional<double> period_s, double mu, bool stretch,
                    double fraction) {
  control::TrajectoryRequest q;
  q.reference = LoadReference(trajectory);
  if (params) q.params = ReadWithCalibration(*params, calibration);
  q.params_source = params.value_or("");
  q.period_s = period_s;
  q.friction_coefficient = mu;
  q.stretch = stretch;
  q.fraction = fraction;
  q.table = true;
  q.command_line = "wmrid.trajectory('" + trajectory + "')";
  const control::TrajectoryReport r = control::DescribeTrajectory(q);
  py::dict d = ToPython(control::ToJson(r));
  d["feasible"] = r.feasible();
  d["table_csv"] = r.table_csv;
  return d;
}

py::dict Score(const std::string& log, const std::optional<std::string>& trajectory,
               const std::optional<std::string>& params) {
  control::ScoreRequest q;
  q.log = ReadRunLog(log);
  q.log_source = log;
  if (params) {
    const RobotConfig cfg = ReadParams(*params);
    q.wheel_radius_m = cfg.physical.geometry.wheel_radius_m;
    q.half_track_m = cfg.physical.geometry.half_track_m;
  }
  if (trajectory) q.reference = LoadReference(*trajectory);
  return ToPython(control::ToJson(control::ScoreLog(q)));
}

py::dict Run(const std::string& plant, const std::string& controller, const std::string& controller_params,
             const std::string& trajectory, std::uint64_t seed, const std::optional<std::string>& calibration,
             double settle_s, double kp, double kd, bool force) {
  control::RunRequest q;
  q.plant = ReadParams(plant);
  q.controller_params = ReadWithCalibration(controller_params, calibration);
  q.reference = LoadReference(trajectory);
  q.controller = ParseControllerKind(controller);
  q.gains = Gains{kp, kd};
  q.seed = seed;
  q.settle_s = settle_s;
  q.force = force;
  q.plant_source = plant;
  q.controller_source = controller_params;
  q.calibration_source = calibration.value_or("");
  q.command_line = "wmrid.run(controller='" + controller + "', trajectory='" + trajectory + "', seed=" +
                   std::to_string(seed) + ")";
  const control::RunOutcome r = control::RunController(q);
  py::dict d = ToPython(control::ToJson(r));
  d["log"] = RunLogDict(r.run.log);
  d["warnings"] = r.warnings;
  return d;
}

py::dict Simulate(const std::string& params, const std::string& commands, std::uint64_t seed,
                  const std::optional<std::string>& calibration, double settle_s, bool no_load,
                  double initial_swing_rad) {
  control::SimulateRequest q;
  q.params = ReadWithCalibration(params, calibration);
  const CsvTable table = ReadCsv(commands, CsvReadOptions{{"t_s", "dac_left_V", "dac_right_V"}, {}, 1});
  q.t_s = table.Column("t_s");
  q.dac_left_V = table.Column("dac_left_V");
  q.dac_right_V = table.Column("dac_right_V");
  q.row_line = table.row_line;
  q.params_source = params;
  q.commands_source = commands;
  q.seed = seed;
  q.settle_s = settle_s;
  q.no_load = no_load;
  q.initial_swing_rad = initial_swing_rad;
  q.command_line = "wmrid.simulate('" + params + "', '" + commands + "', seed=" + std::to_string(seed) + ")";
  const control::SimulateResult r = control::Simulate(q);
  py::dict d = ToPython(control::ToJson(r));
  d["log"] = RunLogDict(r.run.log);
  return d;
}

py::dict CompareParams(const std::string& plant, const std::string& before, const std::string& after,
                       const std::vector<std::string>& trajectories, const std::vector<std::string>& controllers,
                       std::uint64_t seed, const std::optional<std::string>& calibration, bool plant_is_model) {
  CompareOptions o;
  o.trajectories = trajectories;
  o.controllers = controllers;
  o.seed = seed;
  const CompareResult r = control::Compare(ReadParams(plant), ReadWithCalibration(before, calibration),
                                           ReadWithCalibration(after, calibration), o);
  py::dict d = ToPython(control::ToJson(r, control::CompareSources{plant, before, after, plant_is_model}));
  d["text"] = control::FormatCompareTables(r, o, control::CompareSources{plant, before, after, plant_is_model});
  return d;
}

// `calibrate all` on a folder: its AMP_*.csv and Set_*.csv; `out` (optional) gets the calibration file.
py::dict CalibrateAll(const std::string& folder, const std::optional<std::string>& out, bool allow_missing) {
  calibration::CalibrateRequest q = calibration::ReadBenchFolder(folder);
  q.allow_missing = allow_missing;
  const calibration::CalibrateResult r = calibration::Calibrate(q);
  Json outputs = Json::object();
  if (out) {
    CheckOutputsAreNotInputs({}, {{"out", *out}});
    calibration::WriteCalibration(*out, r);
    outputs["calibration"] = *out;
  }
  return ToPython(calibration::ToJson(r, outputs));
}

py::dict IdentifyLogs(const std::string& params, const std::string& calibration, const std::vector<std::string>& logs,
                      const std::optional<std::string>& config, const std::string& method,
                      const std::optional<std::string>& current, const std::vector<std::string>& hold_out,
                      bool validate) {
  namespace fs = std::filesystem;
  id::IdentifyRequest rq;
  rq.reference = ReadParams(params);
  ApplyParamOverlay(calibration, rq.reference);
  rq.calibration = id::ReadCalibrationCovariance(calibration);
  rq.config = config ? id::ReadIdentifyConfig(*config) : id::DefaultConfig();
  if (current) {
    if (*current != "dac" && *current != "readback") throw std::invalid_argument("current: 'dac' or 'readback'");
    rq.config.current = *current == "dac" ? id::CurrentSource::kDac : id::CurrentSource::kReadback;
  }
  if (method != "equation-error" && method != "output-error") {
    throw std::invalid_argument("method: 'equation-error' or 'output-error', not '" + method + "'");
  }
  rq.config_name = config.value_or("default config");
  rq.method = method == "output-error" ? id::Method::kOutputError : id::Method::kEquationError;
  rq.validate = validate;
  rq.sources = {params, calibration, config.value_or("")};
  id::CheckConfig(rq.reference, rq.config, rq.method, rq.config_name);
  if (logs.empty()) throw std::invalid_argument("logs: no run log to fit");
  std::vector<std::string> names;
  auto name_of = [&names](const std::string& path) {
    std::string base = fs::path(path).stem().string(), name = base;
    for (int i = 2; std::find(names.begin(), names.end(), name) != names.end(); ++i) name = base + "_" + std::to_string(i);
    names.push_back(name);
    return name;
  };
  for (const auto& p : logs) rq.runs.push_back({name_of(p), ReadRunLog(p)});
  for (const auto& p : hold_out) rq.hold_out.push_back({name_of(p), ReadRunLog(p)});
  py::dict d = ToPython(id::ToJson(id::Identify(rq)));
  return d;
}

// A robot description's assembled model (models/robot/assembly.hpp) with numpy in and out.
// Speeds u follow `speed_names` (the independent speeds, e.g. u1_forward_mps, u6_yaw_radps, then
// u7_swing_radps with a load); currents follow `motor_names` (the description's drives); q is the
// configuration: {"swing_rad": ..., "steer_rad": [one per unit]} (both optional).
class PyRobot {
 public:
  explicit PyRobot(const std::string& path) : file_(ReadRobotDescription(path)), model_(robot::Assemble(file_.model)) {}
  std::vector<std::string> speed_names() const { return model_.speed_names; }
  std::vector<std::string> motor_names() const { return model_.desc.drive_names; }
  std::vector<std::string> unit_names() const {
    std::vector<std::string> out;
    for (const auto& u : model_.desc.units) out.push_back(u.name);
    return out;
  }
  std::string name() const { return file_.robot; }

  py::array_t<double> MassMatrix(const py::dict& q) const {
    const auto M = robot::MassMatrix(model_, Config(q));
    py::array_t<double> out({model_.n, model_.n});
    auto m = out.mutable_unchecked<2>();
    for (int i = 0; i < model_.n; ++i)
      for (int j = 0; j < model_.n; ++j) m(i, j) = M(i, j);
    return out;
  }
  py::array_t<double> Forward(const py::dict& q, const std::vector<double>& u, const std::vector<double>& currents) const {
    robot::MotorInput<double> in;
    if (currents.size() != static_cast<std::size_t>(model_.n_motors)) {
      throw std::invalid_argument("currents: " + std::to_string(model_.n_motors) + " values expected (motor_names), got " +
                                  std::to_string(currents.size()));
    }
    for (std::size_t k = 0; k < currents.size(); ++k) in.current_A[static_cast<int>(k)] = currents[k];
    return Speeds(robot::ForwardDynamics(model_, Config(q), Vec(u, "u"), in));
  }
  py::dict Inverse(const py::dict& q, const std::vector<double>& u, const std::vector<double>& u_dot) const {
    const auto r = robot::InverseDynamics(model_, Config(q), Vec(u, "u"), Vec(u_dot, "u_dot"));
    std::vector<double> current, torque;
    for (int k = 0; k < model_.n_motors; ++k) current.push_back(r.current_A[k]), torque.push_back(r.torque_Nm[k]);
    py::dict d;
    d["current_A"] = Array(current);
    d["torque_Nm"] = Array(torque);
    d["residual"] = Speeds(r.residual);
    return d;
  }
  py::list Loads(const py::dict& q, const std::vector<double>& u, const std::vector<double>& u_dot) const {
    const auto l = robot::WheelLoads(model_, Config(q), Vec(u, "u"), Vec(u_dot, "u_dot"));
    py::list out;
    for (int k = 0; k < model_.n_units; ++k) {
      py::dict d;
      d["unit"] = model_.desc.units[static_cast<std::size_t>(k)].name;
      d["longitudinal_N"] = l.unit[static_cast<std::size_t>(k)].longitudinal_N;
      d["lateral_N"] = l.unit[static_cast<std::size_t>(k)].lateral_N;
      d["vertical_N"] = l.unit[static_cast<std::size_t>(k)].vertical_N;
      out.append(d);
    }
    return out;
  }

 private:
  robot::Configuration<double> Config(const py::dict& q) const {
    robot::Configuration<double> c;
    for (const auto& [key, value] : q) {
      const std::string k = py::str(key);
      if (k == "swing_rad") {
        c.swing_rad = value.cast<double>();
      } else if (k == "steer_rad") {
        const auto v = value.cast<std::vector<double>>();
        if (v.size() != static_cast<std::size_t>(model_.n_units)) {
          throw std::invalid_argument("q['steer_rad']: one angle per unit (" + std::to_string(model_.n_units) + ") expected");
        }
        for (std::size_t i = 0; i < v.size(); ++i) c.steer_rad[i] = v[i];
      } else {
        throw std::invalid_argument("q: unknown key '" + k + "' (swing_rad, steer_rad)");
      }
    }
    return c;
  }
  robot::Vec4<double> Vec(const std::vector<double>& v, const char* what) const {
    if (v.size() != static_cast<std::size_t>(model_.n)) {
      throw std::invalid_argument(std::string(what) + ": " + std::to_string(model_.n) +
                                  " values expected (speed_names), got " + std::to_string(v.size()));
    }
    robot::Vec4<double> out = robot::Vec4<double>::Zero();
    for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<int>(i)] = v[i];
    return out;
  }
  py::array_t<double> Speeds(const robot::Vec4<double>& v) const {
    return Array(std::vector<double>(v.data(), v.data() + model_.n));
  }
  RobotFile file_;
  robot::RobotModel<double> model_;
};

}  // namespace
}  // namespace wmrid::python

PYBIND11_MODULE(_wmrid, m) {
  using namespace wmrid::python;
  namespace w = wmrid;
  m.doc() = "wmrid: calibrate and identify wheeled mobile robots from their logs (the C++ library's entry points)";
  py::register_exception<w::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<w::NoUsableResult>(m, "NoUsableResult", PyExc_RuntimeError);

  m.def("read_run_log", [](const std::string& path) { return RunLogDict(w::ReadRunLog(path)); }, py::arg("path"),
        "A DESIGN.md §4 run log: its metadata and its columns as numpy arrays (dict 'columns').");
  m.def("trajectory", &Trajectory, py::arg("trajectory"), py::arg("params") = py::none(),
        py::arg("calibration") = py::none(), py::arg("period_s") = py::none(), py::arg("mu") = 0.6,
        py::arg("stretch") = false, py::arg("fraction") = 0.9,
        "A preset, spec or table: peaks, feasibility for a parameter file, the §6.3 stretch and the desired table "
        "(the JSON of `wmrid trajectory`, plus 'feasible' and 'table_csv').");
  m.def("score", &Score, py::arg("log"), py::arg("trajectory") = py::none(), py::arg("params") = py::none(),
        "Tracking indices of a run log by dead reckoning (the JSON of `wmrid score`).");
  m.def("run", &Run, py::arg("plant"), py::arg("controller"), py::arg("controller_params"), py::arg("trajectory"),
        py::arg("seed") = 1, py::arg("calibration") = py::none(), py::arg("settle_s") = 10.0,
        py::arg("kp") = w::kThesisGains.kp, py::arg("kd") = w::kThesisGains.kd, py::arg("force") = false,
        "One closed-loop run (the JSON of `wmrid run`, plus the run log as 'log' and the 'warnings').");
  m.def("simulate", &Simulate, py::arg("params"), py::arg("commands"), py::arg("seed") = 1,
        py::arg("calibration") = py::none(), py::arg("settle_s") = 0.0, py::arg("no_load") = false,
        py::arg("initial_swing_rad") = 0.0,
        "The plant under a DAC command table, open loop (the JSON of `wmrid simulate`, plus the run log as 'log').");
  m.def("calibrate_all", &CalibrateAll, py::arg("folder"), py::arg("out") = py::none(),
        py::arg("allow_missing") = false,
        "Every AMP_*.csv and Set_*.csv of a bench folder (the JSON of `wmrid calibrate all`); `out` gets the "
        "calibration file.");
  m.def("identify", &IdentifyLogs, py::arg("params"), py::arg("calibration"), py::arg("logs"),
        py::arg("config") = py::none(), py::arg("method") = "equation-error", py::arg("current") = py::none(),
        py::arg("hold_out") = std::vector<std::string>{}, py::arg("validate") = false,
        "Identify the parameters from run logs (the JSON of `wmrid identify`): `params` and `calibration` are "
        "parameter files, `logs` the run logs fitted jointly, `hold_out` logs for validation only.");
  py::class_<PyRobot>(m, "Robot", "A robot description's generic model (datasets/robots/*.yaml)")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("name", &PyRobot::name)
      .def_property_readonly("speed_names", &PyRobot::speed_names, "order of u, u_dot and the mass matrix")
      .def_property_readonly("motor_names", &PyRobot::motor_names, "order of the currents")
      .def_property_readonly("unit_names", &PyRobot::unit_names, "order of the wheel loads and q['steer_rad']")
      .def("mass_matrix", &PyRobot::MassMatrix, py::arg("q") = py::dict(), "M(q), n x n in speed_names order")
      .def("forward_dynamics", &PyRobot::Forward, py::arg("q"), py::arg("u"), py::arg("currents"),
           "u_dot for the amplifier currents (motor_names order)")
      .def("inverse_dynamics", &PyRobot::Inverse, py::arg("q"), py::arg("u"), py::arg("u_dot"),
           "the currents (minimum norm when over-actuated), net torques and the residual of unactuated speeds")
      .def("wheel_loads", &PyRobot::Loads, py::arg("q"), py::arg("u"), py::arg("u_dot"),
           "the floor forces on each unit (its own frame: longitudinal, lateral, vertical)");
  m.def("compare", &CompareParams, py::arg("plant"), py::arg("before"), py::arg("after"),
        py::arg("trajectories") = std::vector<std::string>{"SL_1", "SL_2", "LC_1", "LC_2"},
        py::arg("controllers") = std::vector<std::string>{"PD", "FF", "CT"}, py::arg("seed") = 1,
        py::arg("calibration") = py::none(), py::arg("plant_is_model") = false,
        "Before / after / oracle tracking (the JSON of `wmrid compare`, plus the tables as 'text').");
}
