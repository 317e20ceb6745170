// Identification of any described robot from its run logs (robot_identify.hpp).
#include "wmrid/identification/robot_identify.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "wmrid/datasets/error.hpp"
#include "wmrid/identification/calibration_covariance.hpp"
#include "wmrid/models/robot/simulate.hpp"

namespace wmrid::id {
namespace {

std::string Fmt(double v, const char* f = "%.6g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Columns of a log in the description's unit order: driven units' wheel angles, steered units' steer angles.
struct Encoders {
  std::vector<int> wheel_unit, steer_unit;
  std::vector<const std::vector<double>*> wheel, steer;
};

Encoders FindEncoders(const robot::RobotDescription<double>& d, const RobotLog& log) {
  Encoders e;
  auto find = [&](const std::vector<std::pair<std::string, std::vector<double>>>& cols, const std::string& unit,
                  const char* kind) -> const std::vector<double>* {
    for (const auto& [name, v] : cols)
      if (name == unit) return &v;
    throw InputError(log.path, 0, 0, std::string(kind) + "_" + unit + "_rad", "missing column (the description's unit)");
  };
  for (int c = 0; c < static_cast<int>(d.units.size()); ++c) {
    const auto& u = d.units[static_cast<std::size_t>(c)];
    if (u.drive >= 0) e.wheel_unit.push_back(c), e.wheel.push_back(find(log.wheel_rad, u.name, "wheel"));
    if (u.steer >= 0) e.steer_unit.push_back(c), e.steer.push_back(find(log.steer_rad, u.name, "steer"));
  }
  return e;
}

// The log `log` would have been under description `d`: the same currents held over the same
// periods, from its first row's angles and `u0`, read through the encoders (quantized).
RobotLog SimulateLoggedCurrents(const RobotFile& file, const robot::RobotDescription<double>& d, const RobotLog& log,
                                const robot::Vec4<double>& u0) {
  const robot::RobotModel<double> model = robot::Assemble(d);
  const Encoders enc = FindEncoders(d, log);
  robot::RobotSimulator sim(model, file.sensors, file.control);
  robot::SimState s;
  for (std::size_t j = 0; j < enc.wheel.size(); ++j) s.wheel_rad[static_cast<std::size_t>(enc.wheel_unit[j])] = (*enc.wheel[j])[0];
  for (std::size_t j = 0; j < enc.steer.size(); ++j) s.steer_rad[static_cast<std::size_t>(enc.steer_unit[j])] = (*enc.steer[j])[0];
  if (d.load.present && !log.swing_rad.empty()) s.swing_rad = log.swing_rad[0];
  s.u = u0;
  sim.Reset(s);
  RobotLog out = log;
  out.path = log.path + " (simulated under the estimate)";
  for (auto& [name, v] : out.wheel_rad) v.clear();
  for (auto& [name, v] : out.steer_rad) v.clear();
  out.swing_rad.clear();
  const std::size_t N = log.size();
  for (std::size_t k = 0; k < N; ++k) {
    const robot::SimMeasurement m = sim.Measure();
    for (std::size_t j = 0; j < enc.wheel.size(); ++j) out.wheel_rad[j].second.push_back(m.wheel_rad[static_cast<std::size_t>(enc.wheel_unit[j])]);
    for (std::size_t j = 0; j < enc.steer.size(); ++j) out.steer_rad[j].second.push_back(m.steer_rad[static_cast<std::size_t>(enc.steer_unit[j])]);
    if (d.load.present && !log.swing_rad.empty()) out.swing_rad.push_back(m.swing_rad);
    if (k + 1 == N) break;
    robot::MotorInput<double> in;
    for (std::size_t mo = 0; mo < log.current_A.size(); ++mo) in.current_A[static_cast<Eigen::Index>(mo)] = log.current_A[mo].second[k];
    sim.Advance(in, log.control_period_s);
  }
  return out;
}

// The encoder channels' fit % (FitPercent) of the simulation under the logged currents.
std::vector<double> ValidationFit(const RobotFile& file, const robot::RobotDescription<double>& d, const RobotLog& log,
                                  const robot::Vec4<double>& u0) {
  const RobotLog sim = SimulateLoggedCurrents(file, d, log, u0);
  std::vector<double> fit;
  for (std::size_t j = 0; j < log.wheel_rad.size(); ++j) fit.push_back(FitPercent(log.wheel_rad[j].second, sim.wheel_rad[j].second));
  for (std::size_t j = 0; j < log.steer_rad.size(); ++j) fit.push_back(FitPercent(log.steer_rad[j].second, sim.steer_rad[j].second));
  return fit;
}

// The first interval's mean speeds of a log (the validation's start).
robot::Vec4<double> FirstSpeeds(const RobotFile& f, const NamedRobotRun& run, const RobotIdentifySettings& st) {
  RobotIdentifySettings one = st;
  one.min_contact_speed_mps = 0;
  const ConditionedRobotRuns c = ConditionRobotRuns(f, {run}, one);
  return c.problem.intervals.front().u;
}

// S Sigma_c S' over the base parameters (see the header).
Eigen::MatrixXd CalibrationPart(const RobotIdentifyRequest& rq, const BaseParameterResult& base, const RobotRowResult& fit,
                                const RobotRowProblem& problem, const RobotRowOptions& ro) {
  const CalibrationCovariance& c = rq.calibration;
  const auto nb = static_cast<Eigen::Index>(base.base.size());
  BaseParameterResult start = base;
  for (std::size_t i = 0; i < base.base.size(); ++i) start.base[i].value = fit.value[i];
  RobotRowOptions one = ro;
  one.max_iterations = 1;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(nb, static_cast<Eigen::Index>(c.names.size()));
  for (std::size_t k = 0; k < c.names.size(); ++k) {
    const double sigma = std::sqrt(c.covariance(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)));
    if (!(sigma > 0) || c.names[k].find(".amplifier.") != std::string::npos) continue;
    std::vector<double> moved[2];
    for (int side = 0; side < 2; ++side) {
      robot::RobotDescription<double> d = rq.robot.model;
      double* entry = CalibrationEntry(d, c.names[k]);
      if (!entry) throw std::invalid_argument("calibration entry '" + c.names[k] + "' is no drive constant of the description");
      *entry += side == 0 ? sigma : -sigma;
      moved[side] = EstimateRobotRows(start, d, problem, one).value;
    }
    for (Eigen::Index i = 0; i < nb; ++i)
      if (!fit.held[static_cast<std::size_t>(i)])
        S(i, static_cast<Eigen::Index>(k)) = (moved[0][static_cast<std::size_t>(i)] - moved[1][static_cast<std::size_t>(i)]) / (2 * sigma);
  }
  return S * c.covariance * S.transpose();
}

}  // namespace

ConditionedRobotRuns ConditionRobotRuns(const RobotFile& f, const std::vector<NamedRobotRun>& runs,
                                        const RobotIdentifySettings& st) {
  const robot::RobotDescription<double>& d = f.model;
  const robot::RobotModel<double> model = robot::Assemble(d);
  const int n = model.n;
  const int s = st.difference_span;
  if (s < 1 || s > 20) throw std::invalid_argument("difference_span must be within 1 .. 20");
  ConditionedRobotRuns out;
  out.speed_names = model.speed_names;
  out.problem.runs = static_cast<int>(runs.size());
  for (int c = 0; c < model.n_units; ++c) {
    const auto& u = d.units[static_cast<std::size_t>(c)];
    if (robot::IsSteered(u.type) && u.steer < 0) {
      throw NoResult("the steer angle of unit '" + u.name + "' is not logged (it has no steer motor): the equation error needs it");
    }
  }
  for (int r = 0; r < static_cast<int>(runs.size()); ++r) {
    const RobotLog& L = runs[static_cast<std::size_t>(r)].log;
    if (L.robot != f.robot)
      throw InputError(L.path, 0, 0, "robot", "log of robot '" + L.robot + "', the description is of '" + f.robot + "'");
    if (std::abs(L.control_period_s - f.control.period_s) > 1e-9 * f.control.period_s)
      throw InputError(L.path, 0, 0, "control_period_s",
                       Fmt(L.control_period_s) + " s differs from the description's control.period_s " + Fmt(f.control.period_s));
    if (L.current_A.size() != d.drives.size())
      throw InputError(L.path, 0, 0, "", "needs one current_<motor>_A column per motor of the description");
    const int N = static_cast<int>(L.size());
    if (N < 2 * s + 2)
      throw InputError(L.path, 0, 0, "", std::to_string(N) + " samples: the difference stencil needs at least " +
                                             std::to_string(2 * s + 2));
    if (d.load.present && L.load_present && L.swing_rad.empty())
      throw InputError(L.path, 0, 0, "swing_rad", "missing: the load's swing angle");
    const Encoders enc = FindEncoders(d, L);
    const bool swing = d.load.present && L.load_present;
    const double T = L.control_period_s;
    const int first_interval = static_cast<int>(out.problem.intervals.size());
    std::vector<std::uint8_t> moving(static_cast<std::size_t>(N - 1), 1);
    std::vector<std::vector<double>> steer_rate(enc.steer.size(), std::vector<double>(static_cast<std::size_t>(N - 1)));
    for (int m = 0; m + 1 < N; ++m) {
      RobotInterval iv;
      for (std::size_t j = 0; j < enc.steer.size(); ++j)
        iv.q.steer_rad[static_cast<std::size_t>(enc.steer_unit[j])] =
            0.5 * ((*enc.steer[j])[static_cast<std::size_t>(m)] + (*enc.steer[j])[static_cast<std::size_t>(m + 1)]);
      if (swing) iv.q.swing_rad = 0.5 * (L.swing_rad[static_cast<std::size_t>(m)] + L.swing_rad[static_cast<std::size_t>(m + 1)]);
      robot::detail::Eval<double> e;
      const robot::Vec4<double> zero = robot::Vec4<double>::Zero();
      robot::detail::Evaluate(model, iv.q, zero, e);
      const int rows = static_cast<int>(enc.wheel.size() + enc.steer.size()) + (swing ? 1 : 0);
      Eigen::MatrixXd A(rows, n);
      Eigen::VectorXd y(rows);
      int i = 0;
      for (std::size_t j = 0; j < enc.wheel.size(); ++j, ++i) {
        A.row(i) = (e.rate_u[static_cast<std::size_t>(enc.wheel_unit[j])].transpose() * model.C).head(n);
        y[i] = ((*enc.wheel[j])[static_cast<std::size_t>(m + 1)] - (*enc.wheel[j])[static_cast<std::size_t>(m)]) / T;
      }
      for (std::size_t j = 0; j < enc.steer.size(); ++j, ++i) {
        A.row(i) = (e.steer_u[static_cast<std::size_t>(enc.steer_unit[j])].transpose() * model.C).head(n);
        y[i] = ((*enc.steer[j])[static_cast<std::size_t>(m + 1)] - (*enc.steer[j])[static_cast<std::size_t>(m)]) / T;
        steer_rate[j][static_cast<std::size_t>(m)] = y[i];
      }
      if (swing) {
        A.row(i) = model.C.row(robot::kFullU7).head(n);
        y[i] = (L.swing_rad[static_cast<std::size_t>(m + 1)] - L.swing_rad[static_cast<std::size_t>(m)]) / T;
      }
      const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
      if (qr.rank() < n) {
        std::string missing;
        for (int j = 0; j < n; ++j) {
          Eigen::MatrixXd Aj = A;
          Aj.col(j).setZero();
          if (Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(Aj).rank() == qr.rank())
            missing += (missing.empty() ? "" : ", ") + model.speed_names[static_cast<std::size_t>(j)];
        }
        throw NoResult("the encoders of " + L.path + " do not determine the speed(s) " + missing +
                       " of robot '" + f.robot + "' (row " + std::to_string(m) + "): the equation error needs every independent speed");
      }
      iv.u.head(n) = qr.solve(y);
      for (std::size_t mo = 0; mo < L.current_A.size(); ++mo) iv.current_A[static_cast<Eigen::Index>(mo)] = L.current_A[mo].second[static_cast<std::size_t>(m)];
      robot::detail::Evaluate(model, iv.q, iv.u, e);
      for (int c = 0; c < model.n_units; ++c) {
        const auto& w = d.units[static_cast<std::size_t>(c)];
        const double v = w.type == robot::UnitType::kCastor ? e.castor_speed[static_cast<std::size_t>(c)]
                                                              : std::abs(e.rate[static_cast<std::size_t>(c)]) * w.radius_m;
        if (v < st.min_contact_speed_mps) moving[static_cast<std::size_t>(m)] = 0;
      }
      out.problem.intervals.push_back(iv);
    }
    int used = 0;
    for (int k = s; k + s < N; ++k) {
      bool ok = true;
      for (int m = k - s; m < k + s; ++m) ok = ok && moving[static_cast<std::size_t>(m)];
      if (st.skip_steer_reversals)
        for (const auto& rate : steer_rate)
          for (int m = k - s; m + 1 < k + s; ++m)
            ok = ok && rate[static_cast<std::size_t>(m)] * rate[static_cast<std::size_t>(m + 1)] > 0;
      if (!ok) continue;
      RobotRow row;
      row.run = r;
      row.position = k;
      robot::Vec4<double> after = robot::Vec4<double>::Zero(), before = robot::Vec4<double>::Zero();
      for (int m = k - s; m < k + s; ++m) {
        const double w = (s - std::abs(m - k + 0.5)) / (static_cast<double>(s) * s);
        row.intervals.push_back({first_interval + m, w});
        (m >= k ? after : before) += out.problem.intervals[static_cast<std::size_t>(first_interval + m)].u / s;
      }
      row.accel = (after - before) / (s * T);
      out.problem.rows.push_back(row);
      ++used;
    }
    out.rows_per_run.push_back(used);
  }
  return out;
}

RobotIdentifyResult IdentifyRobot(const RobotIdentifyRequest& rq) {
  const RobotIdentifyOptions& o = rq.options;
  const RobotIdentifySettings& st = o.settings;
  if (rq.runs.empty()) throw std::invalid_argument("IdentifyRobot: no run to fit");
  RobotIdentifyResult out;
  out.robot = rq.robot.robot;
  out.robot_source = rq.robot_source;
  out.config_source = o.source;
  const BaseParameterResult& base = o.config.base;
  const std::size_t nb = base.base.size();
  const ConditionedRobotRuns cr = ConditionRobotRuns(rq.robot, rq.runs, st);
  out.speed_names = cr.speed_names;
  for (std::size_t r = 0; r < rq.runs.size(); ++r)
    if (cr.rows_per_run[r] == 0)
      throw NoResult("run " + rq.runs[r].name + " has no row where every wheel rolls faster than " +
                     Fmt(st.min_contact_speed_mps) + " m/s");

  RobotRowOptions ro;
  ro.rows_per_block = st.rows_per_block;
  ro.max_iterations = st.max_iterations;
  ro.ar_order = st.ar_order;
  ro.hac_lags = st.hac_lags;
  ro.threads = st.threads;
  ro.fixed.assign(nb, false);
  for (const std::string& name : o.fixed)
    for (const EstimatedParameter& e : o.config.estimated)
      if (e.name == name) ro.fixed[static_cast<std::size_t>(e.base)] = true;
  const RobotRowResult fit = EstimateRobotRows(base, rq.robot.model, cr.problem, ro);
  out.iterations = fit.iterations;
  out.time_s = fit.time_s;
  out.rms_residual = fit.rms_residual;
  if (!fit.usable) throw NoResult("the equation-error solve did not converge to a usable solution");

  // The discretisation's bias: the same estimator on the logs' currents simulated under the
  // estimate, started there; beta_c = beta - (beta_sim - beta).
  std::vector<double> beta = fit.value, bias(nb, 0.0);
  if (st.discretisation_correction) {
    const robot::RobotDescription<double> at = DescriptionFromBase(base, rq.robot.model, fit.value.data());
    std::vector<NamedRobotRun> sims;
    for (const NamedRobotRun& run : rq.runs)
      sims.push_back({run.name, SimulateLoggedCurrents(rq.robot, at, run.log, FirstSpeeds(rq.robot, run, st))});
    BaseParameterResult start = base;
    for (std::size_t i = 0; i < nb; ++i) start.base[i].value = fit.value[i];
    const ConditionedRobotRuns cs = ConditionRobotRuns(rq.robot, sims, st);
    const RobotRowResult again = EstimateRobotRows(start, rq.robot.model, cs.problem, ro);
    if (!again.usable) throw NoResult("the discretisation correction's fit on the simulated logs is not usable");
    for (std::size_t i = 0; i < nb; ++i) {
      bias[i] = again.value[i] - fit.value[i];
      beta[i] = fit.value[i] - bias[i];
    }
    out.iterations += again.iterations;
    out.time_s += again.time_s;
  }

  // Estimates in the config's order.
  for (const EstimatedParameter& e : o.config.estimated) {
    const std::size_t i = static_cast<std::size_t>(e.base);
    RobotEstimate est;
    est.name = e.name;
    est.combines = base.base[i].expression;
    est.nominal = base.base[i].value;
    est.value = beta[i];
    est.discretisation_bias = bias[i];
    est.std = est.std_fit = fit.std[i];
    est.estimated = !fit.held[i];
    out.estimates.push_back(est);
  }
  out.covariance = fit.covariance;
  if (!rq.calibration.empty()) {
    const Eigen::MatrixXd cal = CalibrationPart(rq, base, fit, cr.problem, ro);
    out.covariance += cal;
    for (std::size_t j = 0; j < out.estimates.size(); ++j) {
      RobotEstimate& e = out.estimates[j];
      const Eigen::Index i = o.config.estimated[j].base;
      e.std_calibration = std::sqrt(std::max(cal(i, i), 0.0));
      e.std = std::sqrt(e.std_fit * e.std_fit + e.std_calibration * e.std_calibration);
    }
  }
  std::vector<std::string> undetermined;
  for (const RobotEstimate& e : out.estimates) {
    if (!e.estimated) continue;
    const double rel = e.std / std::max(std::abs(e.value), 1e-12);
    if (!std::isfinite(e.std) || rel > st.max_relative_std) {
      undetermined.push_back(e.name + (std::isfinite(e.std) ? " (sigma " + Fmt(100 * rel, "%.3g") + " % of its value)" : " (singular information)"));
    } else if (rel > st.weak_relative_std) {
      out.warnings.push_back({kWarningWeaklyExcited, e.name + ": sigma " + Fmt(100 * rel, "%.3g") + " % of its value"});
    }
  }
  if (!undetermined.empty()) {
    std::string list;
    for (const auto& u : undetermined) list += (list.empty() ? "" : ", ") + u;
    throw NoResult("not determined by these logs: " + list +
                   "; excite them, or hold them at the description with status: fixed in --config");
  }

  // Fitted runs: whiteness of every channel and the adequacy gate.
  std::vector<std::string> inadequate;
  for (std::size_t r = 0; r < rq.runs.size(); ++r) {
    RobotRunReport rep;
    rep.name = rq.runs[r].name;
    rep.samples = rq.runs[r].log.size();
    rep.rows = cr.rows_per_run[r];
    for (int j = 0; j < static_cast<int>(cr.speed_names.size()); ++j) {
      const Whiteness w = MeasureWhiteness(fit.whitened[r][static_cast<std::size_t>(j)]);
      rep.whiteness.push_back(w);
      const double lag1 = w.lags.empty() ? 0.0 : w.lags[0];
      if (w.rows > 0 && (w.whitened_rms > st.adequacy.max_whitened_rms || std::abs(lag1) > st.adequacy.max_lag1_autocorrelation)) {
        inadequate.push_back(rep.name + " " + cr.speed_names[static_cast<std::size_t>(j)] + " (whitened rms " +
                             Fmt(w.whitened_rms, "%.3g") + ", lag-1 autocorrelation " + Fmt(lag1, "%.3g") + ")");
      }
    }
    out.runs.push_back(rep);
  }
  if (!inadequate.empty()) {
    std::string list;
    for (const auto& u : inadequate) list += (list.empty() ? "" : "; ") + u;
    const std::string msg = "the residuals are not white: " + list + " (adequacy.max_whitened_rms " +
                            Fmt(st.adequacy.max_whitened_rms) + ", max_lag1_autocorrelation " +
                            Fmt(st.adequacy.max_lag1_autocorrelation) + ")";
    if (st.adequacy.fail_is_error) throw NoResult(msg);
    out.warnings.push_back({kWarningResidualNotWhite, msg});
  }

  out.identified = rq.robot;
  out.identified.model = DescriptionFromBase(base, rq.robot.model, beta.data());

  // Hold-out runs: the simulation under their logged currents.
  std::vector<std::string> poor;
  for (const NamedRobotRun& h : rq.hold_out) {
    ConditionRobotRuns(rq.robot, {h}, st);  // the same checks of the log
    RobotRunReport rep;
    rep.name = h.name;
    rep.used = false;
    rep.samples = h.log.size();
    const Encoders enc = FindEncoders(rq.robot.model, h.log);
    for (int c : enc.wheel_unit) rep.channels.push_back("wheel_" + rq.robot.model.units[static_cast<std::size_t>(c)].name + "_rad");
    for (int c : enc.steer_unit) rep.channels.push_back("steer_" + rq.robot.model.units[static_cast<std::size_t>(c)].name + "_rad");
    const robot::Vec4<double> u0 = FirstSpeeds(rq.robot, h, st);
    rep.fit_identified_percent = ValidationFit(rq.robot, out.identified.model, h.log, u0);
    rep.fit_reference_percent = ValidationFit(rq.robot, rq.robot.model, h.log, u0);
    for (std::size_t c = 0; c < rep.channels.size(); ++c)
      if (rep.fit_identified_percent[c] < st.adequacy.min_validation_fit_percent)
        poor.push_back(h.name + " " + rep.channels[c] + " " + Fmt(rep.fit_identified_percent[c], "%.3g") + " %");
    out.runs.push_back(rep);
  }
  if (!poor.empty()) {
    std::string list;
    for (const auto& u : poor) list += (list.empty() ? "" : ", ") + u;
    const std::string msg = "validation fit below adequacy.min_validation_fit_percent " +
                            Fmt(st.adequacy.min_validation_fit_percent) + ": " + list;
    if (st.adequacy.fail_is_error) throw NoResult(msg);
    out.warnings.push_back({kWarningPoorValidationFit, msg});
  }
  return out;
}

nlohmann::ordered_json ToJson(const RobotIdentifyResult& r) {
  nlohmann::ordered_json j;
  j["robot"] = r.robot;
  j["description_file"] = r.robot_source;
  j["config"] = r.config_source;
  nlohmann::ordered_json p = nlohmann::ordered_json::object();
  for (const RobotEstimate& e : r.estimates) {
    p[e.name] = {{"value", e.value}, {"std", e.std}, {"std_fit", e.std_fit}, {"std_calibration", e.std_calibration},
                 {"nominal", e.nominal}, {"combines", e.combines}, {"estimated", e.estimated},
                 {"discretisation_correction", -e.discretisation_bias}};
  }
  j["parameters"] = p;
  nlohmann::ordered_json fit = nlohmann::ordered_json::object();
  for (const RobotRunReport& rep : r.runs) {
    nlohmann::ordered_json f;
    f["used"] = rep.used;
    f["samples"] = rep.samples;
    if (rep.used) {
      f["rows"] = rep.rows;
      nlohmann::ordered_json w = nlohmann::ordered_json::object();
      for (std::size_t c = 0; c < rep.whiteness.size(); ++c) {
        const Whiteness& x = rep.whiteness[c];
        w[r.speed_names[c]] = {{"rows", x.rows},
                               {"whitened_rms", x.whitened_rms},
                               {"lag1_autocorrelation", x.lags.empty() ? NAN : x.lags[0]},
                               {"lags_outside_band95", x.lags_outside_band}};
      }
      f["whiteness"] = w;
    } else {
      nlohmann::ordered_json v = nlohmann::ordered_json::object();
      for (std::size_t c = 0; c < rep.channels.size(); ++c)
        v[rep.channels[c]] = {{"identified_percent", rep.fit_identified_percent[c]}, {"reference_percent", rep.fit_reference_percent[c]}};
      f["validation_fit"] = v;
    }
    fit[rep.name] = f;
  }
  j["fit"] = fit;
  nlohmann::ordered_json w = nlohmann::ordered_json::array();
  for (const Warning& x : r.warnings) w.push_back({{"kind", x.kind}, {"message", x.message}});
  j["warnings"] = w;
  nlohmann::ordered_json rms = nlohmann::ordered_json::object();
  for (std::size_t c = 0; c < r.rms_residual.size(); ++c) rms[r.speed_names[c]] = r.rms_residual[c];
  j["solver"] = {{"method", "equation error (acceleration form, generic model)"},
                 {"iterations", r.iterations},
                 {"time_s", r.time_s},
                 {"rms_residual", rms}};
  return j;
}

std::string IdentifiedDescriptionHeader(const RobotIdentifyResult& r) {
  std::ostringstream os;
  os << "Identified by wmrid identify --robot " << r.robot_source << " (" << r.config_source << ", " << r.runs.size()
     << " run(s)): the reference description with the base parameters below; everything else as the reference.\n";
  os << "A combination's value is carried by the parameter that leads it; the others keep the reference's values.\n";
  for (const RobotEstimate& e : r.estimates) {
    os << e.name << " = " << Fmt(e.value, "%.9g");
    if (e.estimated) os << " +- " << Fmt(e.std, "%.3g") << " (1 sigma)";
    else os << " (held)";
    os << " [" << e.combines << "; reference " << Fmt(e.nominal, "%.9g") << "]\n";
  }
  return os.str();
}

std::string TextReport(const RobotIdentifyResult& r) {
  std::ostringstream os;
  os << "identification of robot '" << r.robot << "' (" << r.robot_source << ", " << r.config_source << ")\n";
  os << "  equation error, acceleration form: " << r.iterations << " iterations, " << Fmt(1e3 * r.time_s, "%.1f") << " ms\n";
  for (const RobotEstimate& e : r.estimates) {
    os << "  " << e.name << " = " << Fmt(e.value, "%.6g");
    if (e.estimated) os << " +- " << Fmt(e.std, "%.3g");
    else os << " (held)";
    if (e.estimated && e.std_calibration > 0)
      os << " (fit " << Fmt(e.std_fit, "%.3g") << ", calibration " << Fmt(e.std_calibration, "%.3g") << ")";
    os << "   (description " << Fmt(e.nominal, "%.6g") << "; " << e.combines << ")\n";
  }
  for (const RobotRunReport& rep : r.runs) {
    if (rep.used) {
      os << "  fitted " << rep.name << ": " << rep.rows << " rows of " << rep.samples << " samples; whitened rms / lag 1:";
      for (std::size_t c = 0; c < rep.whiteness.size(); ++c)
        os << " " << r.speed_names[c] << " " << Fmt(rep.whiteness[c].whitened_rms, "%.3g") << " / "
           << Fmt(rep.whiteness[c].lags.empty() ? NAN : rep.whiteness[c].lags[0], "%.2f");
      os << "\n";
    } else {
      os << "  held out " << rep.name << ": simulation fit % identified (reference):";
      for (std::size_t c = 0; c < rep.channels.size(); ++c)
        os << " " << rep.channels[c] << " " << Fmt(rep.fit_identified_percent[c], "%.2f") << " ("
           << Fmt(rep.fit_reference_percent[c], "%.2f") << ")";
      os << "\n";
    }
  }
  for (const Warning& w : r.warnings) os << "  warning (" << w.kind << "): " << w.message << "\n";
  return os.str();
}

}  // namespace wmrid::id
