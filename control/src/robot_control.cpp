#include "wmrid/control/robot_control.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "wmrid/control/output.hpp"
#include "wmrid/control/reference.hpp"
#include "wmrid/models/actuator.hpp"

namespace wmrid::control {
namespace {

using robot::Vec4;

// Rates of every unit for independent speed j alone (they are linear in u).
robot::Rates<double> UnitRates(const robot::RobotModel<double>& model, const robot::Configuration<double>& q, int j) {
  Vec4<double> e = Vec4<double>::Zero();
  e[j] = 1;
  return robot::ConfigurationRates(model, q, e);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

RobotOdometry::RobotOdometry(const robot::RobotModel<double>& model, double period_s)
    : model_(&model), T_(period_s), motor_rate_(static_cast<std::size_t>(model.n_motors), 0.0) {
  if (!(period_s > 0)) throw std::invalid_argument("RobotOdometry: the control period must be > 0");
}

void RobotOdometry::Update(const robot::SimMeasurement& m) {
  const auto& units = model_->desc.units;
  const int nu = model_->n_units;
  if (!have_prev_) {
    have_prev_ = true;
    prev_ = m;
    for (int c = 0; c < nu; ++c) q_.steer_rad[c] = m.steer_rad[c];
    return;
  }
  robot::Configuration<double> mid;
  for (int c = 0; c < nu; ++c) mid.steer_rad[c] = 0.5 * (m.steer_rad[c] + prev_.steer_rad[c]);
  std::vector<double> y;
  std::vector<std::array<double, 4>> rows;
  std::array<robot::Rates<double>, 4> partial;
  for (int j = 0; j < model_->n; ++j) partial[static_cast<std::size_t>(j)] = UnitRates(*model_, mid, j);
  for (int c = 0; c < nu; ++c) {
    const auto& w = units[static_cast<std::size_t>(c)];
    if (w.drive >= 0) {
      const double rate = (m.wheel_rad[c] - prev_.wheel_rad[c]) / T_;
      motor_rate_[static_cast<std::size_t>(w.drive)] = rate;
      y.push_back(rate);
      std::array<double, 4> row{};
      for (int j = 0; j < model_->n; ++j) row[j] = partial[static_cast<std::size_t>(j)].wheel_radps[c];
      rows.push_back(row);
    }
    if (robot::IsSteered(w.type)) {
      const double rate = (m.steer_rad[c] - prev_.steer_rad[c]) / T_;
      if (w.steer >= 0) motor_rate_[static_cast<std::size_t>(w.steer)] = rate;
      y.push_back(rate);
      std::array<double, 4> row{};
      for (int j = 0; j < model_->n; ++j) row[j] = partial[static_cast<std::size_t>(j)].steer_radps[c];
      rows.push_back(row);
    }
  }
  Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), model_->n);
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (int j = 0; j < model_->n; ++j) A(static_cast<Eigen::Index>(i), j) = rows[i][static_cast<std::size_t>(j)];
    b[static_cast<Eigen::Index>(i)] = y[i];
  }
  const Eigen::VectorXd u = A.completeOrthogonalDecomposition().solve(b);
  u_.setZero();
  for (int j = 0; j < model_->n; ++j) u_[j] = u[j];
  sigma_ += u_ * T_;
  for (int c = 0; c < nu; ++c) q_.steer_rad[c] = m.steer_rad[c];
  prev_ = m;
}

robot::Mat4<double> PdScale(const RobotFile& description) {
  return robot::MassMatrix(robot::Assemble(description.model), robot::Configuration<double>());
}

Eigen::MatrixXd MotorPartialRates(const robot::RobotModel<double>& model, const robot::Configuration<double>& q) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(model.n, model.n_motors);
  for (int j = 0; j < model.n; ++j) {
    const robot::Rates<double> r = UnitRates(model, q, j);
    for (int c = 0; c < model.n_units; ++c) {
      const auto& w = model.desc.units[static_cast<std::size_t>(c)];
      if (w.drive >= 0) B(j, w.drive) += r.wheel_radps[c];
      if (w.steer >= 0) B(j, w.steer) += r.steer_radps[c];
    }
  }
  return B;
}

// ---------------------------------------------------------------------------------------------

RobotController::RobotController(ControllerKind kind, const RobotFile& est, const RobotTrajectorySpec& trajectory,
                                 Gains gains, int samples, const robot::Mat4<double>* pd_scale)
    : kind_(kind), model_(robot::Assemble(est.model)), dac_range_V_(est.sensors.dac_range_V),
      ref_(model_, trajectory), gains_(gains), T_(est.control.period_s), odo_(model_, T_) {
  if (kind != ControllerKind::kPD && kind != ControllerKind::kFF && kind != ControllerKind::kCT) {
    throw std::invalid_argument("controller " + ControllerName(kind) + " is not built for described robots (PD, FF, CT are)");
  }
  if (samples < 1) throw std::invalid_argument("RobotController: samples must be >= 1");
  if (!std::isfinite(gains.kp) || !std::isfinite(gains.kd)) throw std::invalid_argument("gains must be finite");
  M0_ = pd_scale ? *pd_scale : robot::MassMatrix(model_, robot::Configuration<double>());
  sigma_d_.assign(static_cast<std::size_t>(samples) + 2, Vec4<double>::Zero());
  for (std::size_t k = 1; k < sigma_d_.size(); ++k) {
    const double t = static_cast<double>(k - 1) * T_;
    sigma_d_[k] = sigma_d_[k - 1] + T_ / 6 * (ref_.At(t).u + 4 * ref_.At(t + T_ / 2).u + ref_.At(t + T_).u);
  }
  if (kind == ControllerKind::kFF) {
    auto current = [&](double t) {
      const RobotDesired d = ref_.At(t);
      return robot::InverseDynamics(model_, DesiredConfiguration(d), d.u, d.du).current_A;
    };
    for (int k = 0; k < samples; ++k) {
      const double t = k * T_;
      const robot::MotorVec<double> mean = (current(t) + 4 * current(t + T_ / 2) + current(t + T_)) / 6;
      std::vector<double> row;
      for (int m = 0; m < model_.n_motors; ++m) {
        const double v = AmplifierVoltage(model_.desc.drives[static_cast<std::size_t>(m)], mean[m]);
        row.push_back(std::clamp(v, -dac_range_V_, dac_range_V_));
      }
      ff_dac_V_.push_back(row);
    }
  }
}

Eigen::VectorXd RobotController::Allocate(const Vec4<double>& force) const {
  const Eigen::MatrixXd B = MotorPartialRates(model_, odo_.configuration());
  std::vector<int> rows;
  for (int j = 0; j < model_.n; ++j)
    if (model_.actuated[j]) rows.push_back(j);
  Eigen::MatrixXd G(static_cast<Eigen::Index>(rows.size()), model_.n_motors);
  Eigen::VectorXd f(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    f[r] = force[rows[i]];
    for (int m = 0; m < model_.n_motors; ++m) {
      G(r, m) = B(rows[i], m) * model_.desc.drives[static_cast<std::size_t>(m)].torque_constant_Nm_per_A;
    }
  }
  return G.completeOrthogonalDecomposition().solve(f);
}

std::vector<double> RobotController::Update(int k, const robot::SimMeasurement& meas) {
  odo_.Update(meas);
  const std::size_t kk = std::min(sigma_d_.size() - 1, static_cast<std::size_t>(std::max(0, k)));
  const Vec4<double> u_d = kk > 0 ? Vec4<double>((sigma_d_[kk] - sigma_d_[kk - 1]) / T_) : Vec4<double>::Zero();
  Vec4<double> fb = gains_.kp * (sigma_d_[kk] - odo_.sigma()) + gains_.kd * (u_d - odo_.u());
  for (int j = 0; j < 4; ++j)
    if (j >= model_.n || !model_.actuated[j]) fb[j] = 0;
  const int nm = model_.n_motors;
  std::vector<double> current(static_cast<std::size_t>(nm), 0.0);
  if (kind_ == ControllerKind::kCT) {
    const double t = k * T_;
    const Vec4<double> du = (ref_.At(t + T_).u - ref_.At(t).u) / T_ + fb;
    const robot::InverseResult<double> inv = robot::InverseDynamics(model_, odo_.configuration(), odo_.u(), du);
    for (int m = 0; m < nm; ++m) current[static_cast<std::size_t>(m)] = inv.current_A[m];
  } else {
    const Eigen::VectorXd pd = Allocate(M0_ * fb);
    for (int m = 0; m < nm; ++m) {
      const auto& drive = model_.desc.drives[static_cast<std::size_t>(m)];
      double i = pd[m];
      if (kind_ == ControllerKind::kPD) {
        double radius = 1;
        for (const auto& w : model_.desc.units)
          if (w.drive == m || w.steer == m) radius = w.radius_m;
        i += robot::detail::NoLoad(drive, odo_.MotorRate(m), kSmoothSpeed_mps / radius);
      } else {
        const std::size_t row = std::min(ff_dac_V_.size() - 1, kk);
        i += AmplifierCurrent(drive, ff_dac_V_[row][static_cast<std::size_t>(m)]);
      }
      current[static_cast<std::size_t>(m)] = i;
    }
  }
  std::vector<double> dac(static_cast<std::size_t>(nm));
  bool clamped = false;
  for (int m = 0; m < nm; ++m) {
    double v = AmplifierVoltage(model_.desc.drives[static_cast<std::size_t>(m)], current[static_cast<std::size_t>(m)]);
    if (!std::isfinite(v)) v = 0;
    if (std::abs(v) > dac_range_V_) {
      v = std::copysign(dac_range_V_, v);
      clamped = true;
    }
    dac[static_cast<std::size_t>(m)] = v;
  }
  clamped_samples_ += clamped;
  return dac;
}

// ---------------------------------------------------------------------------------------------

RobotRunResult RunRobotClosedLoop(const RobotFile& plant, RobotController& controller, int samples, std::uint64_t seed,
                                  bool disturbance) {
  if (samples < 1 || samples > kMaxRunSamples) throw std::invalid_argument("RunRobotClosedLoop: bad number of samples");
  robot::SimOptions options;
  options.stiction = true;
  options.disturbance = disturbance;
  options.seed = seed;
  robot::RobotSimulator sim(robot::Assemble(plant.model), plant.sensors, plant.control, options, plant.disturbance);
  robot::SimState start;
  start.steer_rad = controller.reference().At(0).steer_rad;
  sim.Reset(start);
  RobotRunResult out;
  out.peak_current_A.assign(plant.model.drives.size(), 0.0);
  const double T = plant.control.period_s;
  for (int k = 0; k < samples; ++k) {
    const robot::SimMeasurement m = sim.Measure();
    out.t_s.push_back(k * T);
    out.measurements.push_back(m);
    out.states.push_back(sim.state());
    const robot::SimStepInfo info = sim.Step(controller.Update(k, m));
    for (std::size_t mo = 0; mo < out.peak_current_A.size(); ++mo) {
      out.peak_current_A[mo] = std::max(out.peak_current_A[mo], std::abs(info.current_A[mo]));
    }
    out.peak_clamped_samples += info.peak_clamped;
  }
  return out;
}

RobotScore ScoreRobotRun(const robot::RobotModel<double>& plant, const RobotReference& ref, const RobotRunResult& run,
                         double T) {
  const std::size_t n = run.measurements.size();
  if (n < 2) throw std::invalid_argument("ScoreRobotRun: the run needs at least 2 samples");
  RobotOdometry odo(plant, T);
  const double xp = ref.tracking_point_x_m();
  std::vector<double> es(n), ev(n, 0.0), epsi(n), er(n, 0.0), ep(n);
  double s = 0, s_prev = 0, psi_prev = 0, sd_prev = 0, psid_prev = 0;
  for (std::size_t k = 0; k < n; ++k) {
    odo.Update(run.measurements[k]);
    const RobotDesired d = ref.At(run.t_s[k]);
    if (k > 0) {
      const Vec4<double> U = plant.C * odo.u();
      const double beta = ref.At(run.t_s[k] - T / 2).course_rad;
      s += (U[robot::kFullU1] * std::cos(beta) + (U[robot::kFullU2] + xp * U[robot::kFullU6]) * std::sin(beta)) * T;
    }
    const Vec4<double> U_sigma = plant.C * odo.sigma();
    const double psi = U_sigma[robot::kFullU6];
    es[k] = d.s_m - s;
    epsi[k] = d.psi_rad - psi;
    if (k > 0) {
      ev[k] = (d.s_m - sd_prev) / T - (s - s_prev) / T;
      er[k] = (d.psi_rad - psid_prev) / T - (psi - psi_prev) / T;
    }
    ep[k] = std::hypot(d.x_m - run.states[k].x_m, d.y_m - run.states[k].y_m);
    s_prev = s, psi_prev = psi, sd_prev = d.s_m, psid_prev = d.psi_rad;
  }
  RobotScore out;
  out.indices.path_length_m = ErrorIndexOf(es, 0);
  out.indices.forward_speed_mps = ErrorIndexOf(ev, 1);
  out.indices.heading_rad = ErrorIndexOf(epsi, 0);
  out.indices.yaw_rate_radps = ErrorIndexOf(er, 1);
  out.position_m = ErrorIndexOf(ep, 0);
  return out;
}

// ---------------------------------------------------------------------------------------------

const RobotCompareRun* RobotCompareResult::Find(const std::string& trajectory, const std::string& controller,
                                                ParamSet p) const {
  for (const auto& r : runs)
    if (r.trajectory == trajectory && r.controller == controller && r.params == p) return &r;
  return nullptr;
}

namespace {

void CheckSameLayout(const RobotFile& plant, const RobotFile& other, const char* what) {
  const auto& a = plant.model;
  const auto& b = other.model;
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument(std::string("the ") + what + " description " + why + " the plant's ('" + plant.robot + "')");
  };
  if (other.robot != plant.robot) fail("is of robot '" + other.robot + "', not");
  if (a.units.size() != b.units.size() || a.drives.size() != b.drives.size()) fail("has other units or motors than");
  for (std::size_t c = 0; c < a.units.size(); ++c) {
    if (a.units[c].name != b.units[c].name || a.units[c].type != b.units[c].type) fail("has other units than");
  }
  if (other.control.period_s != plant.control.period_s) fail("has another control.period_s than");
}

}  // namespace

RobotCompareResult CompareRobot(const RobotFile& plant, const RobotFile& before, const RobotFile* after,
                                const RobotCompareOptions& o) {
  CheckSameLayout(plant, before, "before");
  if (after) CheckSameLayout(plant, *after, "after");
  const robot::RobotModel<double> plant_model = robot::Assemble(plant.model);
  RobotCompareResult res;
  res.robot = plant.robot;
  res.motors = plant.model.drive_names;
  res.has_after = after != nullptr;
  res.trajectories = o.trajectories.empty() ? DefaultRobotTrajectories(plant_model) : o.trajectories;
  res.controllers = o.controllers;
  std::vector<RobotTrajectorySpec> specs;
  for (const auto& t : res.trajectories) specs.push_back(ParseRobotTrajectory(t, plant_model));
  for (const auto& c : res.controllers) {
    const ControllerKind kind = ParseControllerKind(c);
    if (kind != ControllerKind::kPD && kind != ControllerKind::kFF && kind != ControllerKind::kCT) {
      throw std::invalid_argument("controller " + c + " is not built for described robots; valid: PD, FF, CT");
    }
  }
  struct Job {
    std::size_t trajectory;
    std::string controller;
    ParamSet params;
    const RobotFile* est;
    std::uint64_t seed;
  };
  std::vector<Job> jobs;
  std::uint64_t k = 0;
  for (std::size_t t = 0; t < specs.size(); ++t) {
    for (const auto& c : res.controllers) {
      const std::uint64_t seed = o.seed + k++;
      jobs.push_back({t, c, ParamSet::kBefore, &before, seed});
      if (after) jobs.push_back({t, c, ParamSet::kAfter, after, seed});
      jobs.push_back({t, c, ParamSet::kOracle, &plant, seed});
    }
  }
  res.runs.resize(jobs.size());
  const robot::Mat4<double> pd_scale = PdScale(before);
  auto run = [&](std::size_t i) {
    const Job& j = jobs[i];
    const RobotReference ref(plant_model, specs[j.trajectory]);
    const int samples = RunSamples(ref.duration_s(), plant.control.period_s, o.settle_s);
    RobotController ctrl(ParseControllerKind(j.controller), *j.est, specs[j.trajectory], o.gains, samples, &pd_scale);
    const RobotRunResult rr = RunRobotClosedLoop(plant, ctrl, samples, j.seed, o.disturbance);
    RobotCompareRun& out = res.runs[i];
    out.trajectory = res.trajectories[j.trajectory];
    out.controller = j.controller;
    out.params = j.params;
    out.score = ScoreRobotRun(plant_model, ref, rr, plant.control.period_s);
    out.peak_current_A = rr.peak_current_A;
    out.dac_clamped_samples = ctrl.clamped_samples();
  };
  const int threads = std::max(1, std::min<int>(o.threads, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  for (int w = 0; w < threads; ++w) {
    pool.emplace_back([&, w] {
      try {
        for (std::size_t i = static_cast<std::size_t>(w); i < jobs.size(); i += static_cast<std::size_t>(threads)) run(i);
      } catch (...) {
        errors[static_cast<std::size_t>(w)] = std::current_exception();
      }
    });
  }
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return res;
}

Json ToJson(const RobotCompareResult& r) {
  Json results = Json::array();
  for (const auto& run : r.runs) {
    Json peak = Json::object();
    for (std::size_t m = 0; m < r.motors.size(); ++m) peak[r.motors[m]] = run.peak_current_A[m];
    results.push_back(Json{{"trajectory", run.trajectory},
                           {"controller", run.controller},
                           {"params", ParamSetName(run.params)},
                           {"indices", ToJson(run.score.indices)},
                           {"position_error_m", Json{{"rms", run.score.position_m.rms},
                                                     {"max", run.score.position_m.max},
                                                     {"ss", run.score.position_m.ss}}},
                           {"peak_current_A", peak},
                           {"dac_clamped_samples", run.dac_clamped_samples}});
  }
  return Json{{"robot", r.robot}, {"results", results}};
}

std::string FormatText(const RobotCompareResult& r) {
  std::ostringstream os;
  os << "RMS path error [mm] of " << r.robot << " (controllers from before / after / oracle; the plant is the truth)\n";
  char buf[200];
  std::snprintf(buf, sizeof buf, "  %-14s %-4s %10s %10s %10s\n", "trajectory", "", "before", "after", "oracle");
  os << buf;
  for (const auto& t : r.trajectories) {
    for (const auto& c : r.controllers) {
      auto mm = [&](ParamSet p) -> std::string {
        const RobotCompareRun* run = r.Find(t, c, p);
        if (!run) return "-";
        char v[32];
        std::snprintf(v, sizeof v, "%.3f", 1e3 * run->score.indices.path_length_m.rms);
        return v;
      };
      std::snprintf(buf, sizeof buf, "  %-14s %-4s %10s %10s %10s\n", t.c_str(), c.c_str(), mm(ParamSet::kBefore).c_str(),
                    mm(ParamSet::kAfter).c_str(), mm(ParamSet::kOracle).c_str());
      os << buf;
    }
  }
  if (!r.has_after) os << "  (no identified description: the after column is empty)\n";
  return os.str();
}

std::vector<std::string> SplitNameList(const std::string& list, const std::string& option) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  if (out.empty()) throw std::invalid_argument(option + " '" + list + "': an empty list (give comma-separated names)");
  return out;
}

}  // namespace wmrid::control
