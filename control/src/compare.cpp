#include "wmrid/control/compare.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "wmrid/control/reference.hpp"
#include "wmrid/control/runner.hpp"

namespace wmrid {

const char* ParamSetName(ParamSet s) {
  switch (s) {
    case ParamSet::kBefore: return "before";
    case ParamSet::kAfter: return "after";
    case ParamSet::kOracle: return "oracle";
  }
  return "?";
}

const CompareRun* CompareResult::Find(const std::string& trajectory, const std::string& controller,
                                      ParamSet p) const {
  for (const auto& r : runs)
    if (r.trajectory == trajectory && r.controller == controller && r.params == p) return &r;
  return nullptr;
}

namespace {

void CheckSameRobot(const RobotConfig& plant, const RobotConfig& other, const char* what) {
  if (other.robot != plant.robot) {
    throw std::invalid_argument(std::string("the ") + what + " parameters are for robot '" + other.robot +
                                "' but the plant is '" + plant.robot + "'");
  }
  if (other.control.period_s != plant.control.period_s) {
    throw std::invalid_argument(std::string("the ") + what + " parameters' control.period_s differs from the plant's");
  }
}

CompareRun RunOne(const RobotConfig& plant_in, const RobotConfig& est_in, const Reference& ref,
                  const std::string& controller, ParamSet which, std::uint64_t seed, const CompareOptions& o) {
  RobotConfig plant = plant_in, est = est_in;
  ApplyLoad(ref.load(), &plant);
  ApplyLoad(ref.load(), &est);
  const int samples = RunSamples(ref.duration_s(), plant.control.period_s);
  CompareRun out;
  out.trajectory = ref.name();
  out.controller = controller;
  out.params = which;

  RunOptions ro;
  ro.seed = seed;
  ro.samples = samples;
  ro.trajectory = ref.name();
  ro.plant.disturbance = o.disturbance;
  const DesiredColumns desired = MakeDesiredColumns(ref, plant.control.period_s, samples);
  ro.desired = &desired;
  RunResult rr;
  if (controller == "FFOL") {
    out.ff_table = MakeFeedForwardTable(est, ref, samples);
    ReplayController replay(out.ff_table.dac_left_V, out.ff_table.dac_right_V, "FFOL");
    rr = RunClosedLoop(plant, replay, ro);
  } else {
    auto ctrl = MakeController(ParseControllerKind(controller), est, ref, o.gains, samples);
    if (auto* ff = dynamic_cast<FeedForwardController*>(ctrl.get())) out.ff_table = ff->table();
    rr = RunClosedLoop(plant, *ctrl, ro);
  }
  const double r = plant.physical.geometry.wheel_radius_m, b = plant.physical.geometry.half_track_m;
  out.indices = ScoreRun(rr.log, r, b);
  const DeadReckoning dr = DeadReckon(rr.log, r, b);
  out.t_s = rr.log.t_s;
  for (std::size_t k = 0; k < rr.log.size(); ++k) {
    out.path_error_m.push_back(dr.s_m[k] - rr.log.s_d_m[k]);
    out.speed_error_mps.push_back(dr.u1_mps[k] - rr.log.u1_d_mps[k]);
    out.heading_error_rad.push_back(dr.psi_rad[k] - rr.log.psi_d_rad[k]);
    out.yaw_rate_error_radps.push_back(dr.u6_radps[k] - rr.log.u6_d_radps[k]);
    const DesiredState d = ref.At(rr.log.t_s[k]);
    out.desired_du1_mps2.push_back(d.du1_mps2);
    out.desired_x_m.push_back(d.x_m);
    out.desired_y_m.push_back(d.y_m);
    out.floor_x_m.push_back(rr.states[k].x_m);
    out.floor_y_m.push_back(rr.states[k].y_m);
  }
  out.dac_clamped_samples = rr.dac_clamped_samples;
  out.peak_current_A = std::max(rr.peak_current_A[0], rr.peak_current_A[1]);
  return out;
}

}  // namespace

CompareResult Compare(const RobotConfig& plant, const RobotConfig& before, const RobotConfig& after,
                      const CompareOptions& o) {
  CheckSameRobot(plant, before, "before");
  CheckSameRobot(plant, after, "after");
  for (const auto& c : o.controllers)
    if (c != "FFOL") ParseControllerKind(c);  // throws, listing the names
  std::vector<Reference> refs;
  for (const auto& t : o.trajectories) refs.push_back(LoadReference(t));
  CompareResult res;
  std::uint64_t k = 0;
  for (const auto& ref : refs) {
    for (const auto& c : o.controllers) {
      const std::uint64_t seed = o.seed + k++;
      res.runs.push_back(RunOne(plant, before, ref, c, ParamSet::kBefore, seed, o));
      res.runs.push_back(RunOne(plant, after, ref, c, ParamSet::kAfter, seed, o));
      res.runs.push_back(RunOne(plant, plant, ref, c, ParamSet::kOracle, seed, o));
    }
  }
  return res;
}

ThesisPattern CheckThesisPattern(const CompareResult& result) {
  ThesisPattern p;
  std::vector<std::string> trajectories;
  for (const auto& r : result.runs)
    if (std::find(trajectories.begin(), trajectories.end(), r.trajectory) == trajectories.end())
      trajectories.push_back(r.trajectory);
  p.ahead_then_behind = p.ff_close_to_pd = p.ct_about_half = !trajectories.empty();
  for (const auto& t : trajectories) {
    const CompareRun* ff = result.Find(t, "FF", ParamSet::kBefore);
    const CompareRun* pd = result.Find(t, "PD", ParamSet::kBefore);
    const CompareRun* ct = result.Find(t, "CT", ParamSet::kBefore);
    if (!ff || !pd || !ct) {
      p.ahead_then_behind = p.ff_close_to_pd = p.ct_about_half = false;
      continue;
    }
    ThesisPattern::PerTrajectory row;
    row.trajectory = t;
    // Mean path error where the desired acceleration is clearly positive / negative.
    double peak = 0;
    for (double a : ff->desired_du1_mps2) peak = std::max(peak, std::abs(a));
    double sa = 0, sd = 0;
    int na = 0, nd = 0;
    for (std::size_t k = 0; k < ff->t_s.size(); ++k) {
      if (ff->desired_du1_mps2[k] > 0.2 * peak) sa += ff->path_error_m[k], ++na;
      if (ff->desired_du1_mps2[k] < -0.2 * peak) sd += ff->path_error_m[k], ++nd;
    }
    row.ff_mean_error_accel_m = na ? sa / na : 0;
    row.ff_mean_error_decel_m = nd ? sd / nd : 0;
    row.ff_ahead_then_behind = row.ff_mean_error_accel_m > 0 && row.ff_mean_error_decel_m < 0;
    row.ff_over_pd_rms = ff->indices.path_length_m.rms / pd->indices.path_length_m.rms;
    row.ct_over_pd_rms = ct->indices.path_length_m.rms / pd->indices.path_length_m.rms;
    p.ahead_then_behind = p.ahead_then_behind && row.ff_ahead_then_behind;
    p.ff_close_to_pd = p.ff_close_to_pd && row.ff_over_pd_rms >= 0.67 && row.ff_over_pd_rms <= 1.5;
    p.ct_about_half = p.ct_about_half && row.ct_over_pd_rms >= 0.3 && row.ct_over_pd_rms <= 0.7;
    p.rows.push_back(row);
  }
  std::ostringstream os;
  os << "With the nominal parameters on the truth plant: FF "
     << (p.ahead_then_behind ? "is" : "is not") << " ahead of the desired path while accelerating and behind it "
     << "while decelerating on every trajectory; FF's RMS path error "
     << (p.ff_close_to_pd ? "is" : "is not") << " close to PD's (ratio within 0.67-1.5 on every trajectory); "
     << "CT's " << (p.ct_about_half ? "is" : "is not") << " about half of PD's (ratio within 0.3-0.7). Ratios:";
  for (const auto& r : p.rows) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " %s FF/PD %.2f, CT/PD %.2f, FF mean error %+.4f m accelerating, %+.4f m decelerating;",
                  r.trajectory.c_str(), r.ff_over_pd_rms, r.ct_over_pd_rms, r.ff_mean_error_accel_m,
                  r.ff_mean_error_decel_m);
    os << buf;
  }
  p.summary = os.str();
  if (!p.summary.empty() && p.summary.back() == ';') p.summary.back() = '.';
  return p;
}

}  // namespace wmrid
