// The identification config (datasets/concic3/identify.yaml is the default, documented there).
#include <opencv2/core.hpp>
#include <set>

#include "wmrid/datasets/atomic_file.hpp"
#include "wmrid/datasets/error.hpp"
#include "wmrid/datasets/structured_file.hpp"
#include "wmrid/identification/identify.hpp"

namespace wmrid::id {

IdentifyConfig DefaultConfig() {
  IdentifyConfig c;
  auto add = [&c](const char* name, ParamStatus s) { c.parameters.push_back(ParamSpec{name, s, {}, 0}); };
  add("base.effective_mass_kg", ParamStatus::kFree);
  add("base.effective_yaw_inertia_kgm2", ParamStatus::kFree);
  add("tire.rolling_coefficient", ParamStatus::kFree);
  add("tire.speed_coefficient_s_per_m", ParamStatus::kFree);
  add("load.mass_kg", ParamStatus::kFree);
  add("base.load_first_moment_kgm", ParamStatus::kFree);
  add("load.pivot_damping_Nms", ParamStatus::kFree);
  // The load's equation is homogeneous in (F, J, c): only F/J and c/J are excited; J is held.
  add("base.load_swing_inertia_kgm2", ParamStatus::kFixed);
  return c;
}


const char* RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone: return "none";
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
  }
  return "?";
}

namespace {

// One of `allowed` (the config's lower-case spelling), as Ceres's enum.
ceres::LinearSolverType LinearSolverChoice(const StructuredReader& rd, const cv::FileNode& n, const std::string& key,
                                           const std::set<std::string>& allowed) {
  const std::string name = rd.OneOf(n, key, allowed);
  ceres::LinearSolverType type = ceres::DENSE_QR;
  if (!ceres::StringToLinearSolverType(name, &type)) rd.Fail(key, "'" + name + "' is not a Ceres linear solver");
  return type;
}

void ReadParameters(const StructuredReader& rd, const cv::FileNode& ps, IdentifyConfig* c) {
  if (!ps.isSeq()) rd.Fail("parameters", "expected a list of {name, status[, value, std]}");
  c->parameters.clear();
  int i = 0;
  for (const auto& item : ps) {
    const std::string where = "parameters[" + std::to_string(i++) + "]";
    rd.Keys(item, where, {"name", "status", "value", "std"});
    ParamSpec s;
    s.name = rd.Str(item["name"], where + ".name");
    if (!IsKnownName(s.name))
      rd.Fail(where + ".name", "unknown parameter '" + s.name +
                                  "' (a scalar schema name of DESIGN.md §3 or a base.* combination)");
    const std::string st = item["status"].isNone() ? "free" : rd.OneOf(item["status"], where + ".status", {"free", "fixed", "prior"});
    s.status = st == "free" ? ParamStatus::kFree : st == "fixed" ? ParamStatus::kFixed : ParamStatus::kPrior;
    if (!item["value"].isNone()) s.value = rd.Num(item["value"], where + ".value");
    if (s.status == ParamStatus::kPrior) {
      if (item["std"].isNone()) rd.Fail(where + ".std", "a prior needs its std");
      if (!s.value) rd.Fail(where + ".value", "a prior needs its value (the mean)");
      s.prior_std = rd.Pos(item["std"], where + ".std");
    } else if (!item["std"].isNone()) {
      rd.Fail(where + ".std", "std is only for status: prior");
    }
    for (const auto& o : c->parameters)
      if (o.name == s.name) rd.Fail(where + ".name", "parameter '" + s.name + "' is listed twice");
    c->parameters.push_back(s);
  }
}

// swing_offset, distribution, current, residual_form, robust_loss, instruments.
void ReadChoices(const StructuredReader& rd, const cv::FileNode& root, IdentifyConfig* c) {
  if (!root["swing_offset"].isNone())
    c->swing_offset = rd.OneOf(root["swing_offset"], "swing_offset", {"per_run", "none"}) == "per_run";
  if (!root["calibration_covariance"].isNone())
    c->calibration_covariance =
        rd.OneOf(root["calibration_covariance"], "calibration_covariance", {"include", "ignore"}) == "include";
  if (!root["distribution"].isNone())
    c->distribution = rd.OneOf(root["distribution"], "distribution", {"scale", "body"}) == "scale" ? Distribution::kScale
                                                                                               : Distribution::kBody;
  if (!root["current"].isNone())
    c->current = rd.OneOf(root["current"], "current", {"dac", "readback"}) == "dac" ? CurrentSource::kDac
                                                                                   : CurrentSource::kReadback;
  if (!root["residual_form"].isNone())
    c->acceleration_form = rd.OneOf(root["residual_form"], "residual_form", {"acceleration", "current"}) == "acceleration";
  if (!root["robust_loss"].isNone()) {
    const cv::FileNode n = root["robust_loss"];
    rd.Keys(n, "robust_loss", {"type", "scale"});
    if (!n["type"].isNone()) {
      const std::string t = rd.OneOf(n["type"], "robust_loss.type", {"none", "huber", "cauchy"});
      c->robust_loss = t == "huber" ? RobustLoss::kHuber : t == "cauchy" ? RobustLoss::kCauchy : RobustLoss::kNone;
    }
    if (!n["scale"].isNone()) c->robust_scale = rd.Pos(n["scale"], "robust_loss.scale");
  }
  if (!root["instruments"].isNone()) {
    const cv::FileNode n = root["instruments"];
    rd.Keys(n, "instruments", {"type", "iterations"});
    if (!n["type"].isNone())
      c->instruments = rd.OneOf(n["type"], "instruments.type", {"reference", "none"}) == "reference" ? Instruments::kReference
                                                                                               : Instruments::kNone;
    if (!n["iterations"].isNone()) c->instrument_iterations = rd.Int(n["iterations"], "instruments.iterations", 1, 100);
  }
}

// noise, min_contact_speed_mps, identifiability, chunk_samples, wheel_difference_span.
void ReadNoiseAndRows(const StructuredReader& rd, const cv::FileNode& root, IdentifyConfig* c) {
  if (!root["noise"].isNone()) {
    rd.Keys(root["noise"], "noise", {"ar_order", "hac_lags", "swing_covariance"});
    if (!root["noise"]["swing_covariance"].isNone())
      c->swing_quantization_covariance =
          rd.OneOf(root["noise"]["swing_covariance"], "noise.swing_covariance", {"kernel", "quantization"}) == "quantization";
    if (!root["noise"]["hac_lags"].isNone()) c->hac_lags = rd.Int(root["noise"]["hac_lags"], "noise.hac_lags", 0, 1000);
    if (!root["noise"]["ar_order"].isNone()) c->ar_order = rd.Int(root["noise"]["ar_order"], "noise.ar_order", 0, 10);
  }
  if (!root["min_contact_speed_mps"].isNone())
    c->min_contact_speed_mps = rd.Pos(root["min_contact_speed_mps"], "min_contact_speed_mps");
  if (!root["identifiability"].isNone()) {
    const cv::FileNode n = root["identifiability"];
    rd.Keys(n, "identifiability", {"max_relative_std", "weak_relative_std"});
    if (!n["max_relative_std"].isNone()) c->max_relative_std = rd.Pos(n["max_relative_std"], "identifiability.max_relative_std");
    if (!n["weak_relative_std"].isNone()) c->weak_relative_std = rd.Pos(n["weak_relative_std"], "identifiability.weak_relative_std");
  }
  if (!root["chunk_samples"].isNone()) c->chunk_samples = rd.Int(root["chunk_samples"], "chunk_samples", 1, 100000);
  if (!root["wheel_difference_span"].isNone())
    c->wheel_difference_span = rd.Int(root["wheel_difference_span"], "wheel_difference_span", 1, 50);
}

void ReadSolver(const StructuredReader& rd, const cv::FileNode& n, SolverConfig* s) {
  rd.Keys(n, "solver", {"max_iterations", "threads", "function_tolerance", "gradient_tolerance",
                        "parameter_tolerance", "linear_solver"});
  if (!n["max_iterations"].isNone()) s->max_iterations = rd.Int(n["max_iterations"], "solver.max_iterations", 1, 100000);
  if (!n["threads"].isNone()) s->threads = rd.Int(n["threads"], "solver.threads", 1, 256);
  if (!n["function_tolerance"].isNone()) s->function_tolerance = rd.Pos(n["function_tolerance"], "solver.function_tolerance");
  if (!n["gradient_tolerance"].isNone()) s->gradient_tolerance = rd.Pos(n["gradient_tolerance"], "solver.gradient_tolerance");
  if (!n["parameter_tolerance"].isNone()) s->parameter_tolerance = rd.Pos(n["parameter_tolerance"], "solver.parameter_tolerance");
  if (!n["linear_solver"].isNone())
    s->linear_solver = LinearSolverChoice(rd, n["linear_solver"], "solver.linear_solver", {"dense_qr", "dense_normal_cholesky"});
}

void ReadOutputError(const StructuredReader& rd, const cv::FileNode& n, OutputErrorConfig* o) {
  rd.Keys(n, "output_error", {"segment_samples", "substeps", "linear_solver", "noise", "disturbance_std_Nm",
                              "disturbance_passes", "disturbance_pass_iterations", "continuity_angle_std_rad",
                              "continuity_rate_std_radps"});
  if (!n["segment_samples"].isNone()) o->segment_samples = rd.Int(n["segment_samples"], "output_error.segment_samples", 2, 10000);
  if (!n["substeps"].isNone()) o->substeps = rd.Int(n["substeps"], "output_error.substeps", 1, 100);
  if (!n["linear_solver"].isNone())
    o->linear_solver = LinearSolverChoice(rd, n["linear_solver"], "output_error.linear_solver",
                                          {"sparse_schur", "sparse_normal_cholesky", "dense_qr", "dense_schur"});
  if (!n["noise"].isNone())
    o->noise = rd.OneOf(n["noise"], "output_error.noise", {"process", "measurement"}) == "process" ? OutputNoise::kProcess
                                                                                                : OutputNoise::kMeasurement;
  if (!n["disturbance_std_Nm"].isNone())
    o->disturbance_std_Nm = rd.Pos(n["disturbance_std_Nm"], "output_error.disturbance_std_Nm");
  if (!n["disturbance_passes"].isNone())
    o->disturbance_passes = rd.Int(n["disturbance_passes"], "output_error.disturbance_passes", 0, 20);
  if (!n["disturbance_pass_iterations"].isNone())
    o->disturbance_pass_iterations =
        rd.Int(n["disturbance_pass_iterations"], "output_error.disturbance_pass_iterations", 1, 1000);
  if (!n["continuity_angle_std_rad"].isNone())
    o->continuity_angle_std_rad = rd.Pos(n["continuity_angle_std_rad"], "output_error.continuity_angle_std_rad");
  if (!n["continuity_rate_std_radps"].isNone())
    o->continuity_rate_std_radps = rd.Pos(n["continuity_rate_std_radps"], "output_error.continuity_rate_std_radps");
}

void ReadAdequacy(const StructuredReader& rd, const cv::FileNode& n, AdequacyConfig* a) {
  rd.Keys(n, "adequacy", {"max_whitened_rms", "max_lag1_autocorrelation", "min_validation_fit_percent",
                          "max_readback_offset_A", "on_failure"});
  if (!n["max_whitened_rms"].isNone()) a->max_whitened_rms = rd.Pos(n["max_whitened_rms"], "adequacy.max_whitened_rms");
  if (!n["max_lag1_autocorrelation"].isNone())
    a->max_lag1_autocorrelation = rd.Pos(n["max_lag1_autocorrelation"], "adequacy.max_lag1_autocorrelation");
  if (!n["min_validation_fit_percent"].isNone())
    a->min_validation_fit_percent = rd.Num(n["min_validation_fit_percent"], "adequacy.min_validation_fit_percent");
  if (!n["max_readback_offset_A"].isNone())
    a->max_readback_offset_A = rd.Pos(n["max_readback_offset_A"], "adequacy.max_readback_offset_A");
  if (!n["on_failure"].isNone())
    a->fail_is_error = rd.OneOf(n["on_failure"], "adequacy.on_failure", {"error", "warn"}) == "error";
}

}  // namespace

IdentifyConfig ReadIdentifyConfig(const std::string& path) {
  const StructuredReader rd{path};
  const bool json = path.size() > 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  cv::FileStorage fs;
  OpenStructuredFile(path, json, &fs);
  const cv::FileNode root = fs.root();
  IdentifyConfig c = DefaultConfig();
  if (root.isNone() || root.empty()) return c;
  rd.Keys(root, "", {"parameters", "distribution", "current", "robust_loss", "noise", "min_contact_speed_mps",
                     "identifiability", "chunk_samples", "wheel_difference_span", "residual_form", "instruments", "solver", "output_error", "description",
                     "swing_offset", "adequacy", "calibration_covariance"});
  if (!root["parameters"].isNone()) ReadParameters(rd, root["parameters"], &c);
  ReadChoices(rd, root, &c);
  ReadNoiseAndRows(rd, root, &c);
  if (!root["solver"].isNone()) ReadSolver(rd, root["solver"], &c.solver);
  if (!root["output_error"].isNone()) ReadOutputError(rd, root["output_error"], &c.output_error);
  if (!root["adequacy"].isNone()) ReadAdequacy(rd, root["adequacy"], &c.adequacy);
  if (c.robust_loss != RobustLoss::kNone) c.chunk_samples = 1;  // a Ceres loss acts on a whole residual block
  if (c.parameters.empty()) rd.Fail("parameters", "no parameter listed");
  return c;
}

}  // namespace wmrid::id
