#include "wmrid/calibration/noload.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "wmrid/datasets/csv.hpp"
#include "wmrid/datasets/error.hpp"

namespace wmrid::calibration {
namespace {

double MetaNumber(const CsvTable& t, const std::string& key, double given) {
  if (given > 0) return given;
  const auto v = t.Meta(key);
  if (!v) throw InputError(t.path, 0, 0, key, "metadata '# " + key + ":' is missing");
  double x = 0;
  if (!ParseNumber(*v, &x) || !(x > 0)) {
    throw InputError(t.path, t.MetaLine(key), 0, key, "must be a positive number, not '" + *v + "'");
  }
  return x;
}

// The optional `# direction:` (forward | reverse) must agree with the signs of the speeds, and
// the no-load current, which only balances friction, has the sign of the speed: a file whose
// speeds or currents mostly have the other sign was recorded or exported with a flipped sign, and
// fitting it would put one direction's curve into the other's.
void CheckDirection(const CsvTable& t, const NoloadData& d) {
  if (const auto dir = t.Meta("direction")) {
    if (*dir != "forward" && *dir != "reverse") {
      throw InputError(t.path, t.MetaLine("direction"), 0, "direction", "must be forward or reverse, not '" + *dir + "'");
    }
    const int sign = *dir == "forward" ? +1 : -1;
    std::size_t wrong = 0, first = 0;
    for (std::size_t i = 0; i < d.wheel_speed_radps.size(); ++i) {
      if (sign * d.wheel_speed_radps[i] < 0 && wrong++ == 0) first = i;
    }
    if (wrong > 0) {
      throw InputError(t.path, t.MetaLine("direction"), 0, "direction",
                       *dir + ", but " + std::to_string(wrong) + " of " + std::to_string(d.wheel_speed_radps.size()) +
                           " wheel speeds are " + (sign > 0 ? "negative" : "positive") + " (the first at line " +
                           std::to_string(d.line[first]) + "): the metadata contradicts the speeds");
    }
  }
  std::size_t moving = 0, wrong = 0, first = 0;
  for (std::size_t i = 0; i < d.current_A.size(); ++i) {
    if (d.wheel_speed_radps[i] == 0) continue;
    ++moving;
    if ((d.current_A[i] > 0) != (d.wheel_speed_radps[i] > 0) && wrong++ == 0) first = i;
  }
  if (moving > 0 && 2 * wrong > moving) {
    throw InputError(t.path, 0, 0, "current_A",
                     std::to_string(wrong) + " of " + std::to_string(moving) +
                         " no-load currents have the opposite sign of their wheel speed (the first at line " +
                         std::to_string(d.line[first]) +
                         "): the no-load current balances friction and has the sign of the speed (current or speed sign "
                         "flipped?)");
  }
}

}  // namespace

NoloadData ReadNoloadData(const std::string& path, double armature_resistance_ohm, double gear_ratio) {
  CsvReadOptions opt;
  opt.required = {"voltage_V", "current_A", "wheel_speed_radps"};
  opt.min_rows = 1;
  const CsvTable t = ReadCsv(path, opt);
  NoloadData d;
  d.paths = {path};
  d.drive = t.Meta("drive").value_or("");
  d.drive_line = t.MetaLine("drive");
  d.motor_set = t.Meta("motor_set").value_or(d.drive);
  if (d.motor_set.empty()) throw InputError(path, 0, 0, "motor_set", "metadata '# motor_set:' is missing");
  d.armature_resistance_ohm = MetaNumber(t, "armature_resistance_ohm", armature_resistance_ohm);
  d.gear_ratio = MetaNumber(t, "gear_ratio", gear_ratio);
  d.voltage_V = t.Column("voltage_V");
  d.current_A = t.Column("current_A");
  d.wheel_speed_radps = t.Column("wheel_speed_radps");
  if (t.Has("wheel_speed_err_radps")) d.wheel_speed_err_radps = t.Column("wheel_speed_err_radps");
  d.line = t.row_line;
  d.file.assign(d.line.size(), 0);
  CheckDirection(t, d);
  return d;
}

void MergeNoloadData(NoloadData& into, const NoloadData& more) {
  if (more.armature_resistance_ohm != into.armature_resistance_ohm) {
    throw InputError(more.paths.front(), 0, 0, "armature_resistance_ohm",
                     "differs from " + into.paths.front() + " of the same motor set " + into.motor_set);
  }
  if (more.gear_ratio != into.gear_ratio) {
    throw InputError(more.paths.front(), 0, 0, "gear_ratio",
                     "differs from " + into.paths.front() + " of the same motor set " + into.motor_set);
  }
  const bool both_err = !into.wheel_speed_err_radps.empty() && !more.wheel_speed_err_radps.empty();
  const std::size_t base = into.paths.size();
  into.paths.insert(into.paths.end(), more.paths.begin(), more.paths.end());
  auto app = [](std::vector<double>& a, const std::vector<double>& b) { a.insert(a.end(), b.begin(), b.end()); };
  app(into.voltage_V, more.voltage_V);
  app(into.current_A, more.current_A);
  app(into.wheel_speed_radps, more.wheel_speed_radps);
  if (both_err) app(into.wheel_speed_err_radps, more.wheel_speed_err_radps);
  else into.wheel_speed_err_radps.clear();
  into.line.insert(into.line.end(), more.line.begin(), more.line.end());
  for (std::size_t f : more.file) into.file.push_back(base + f);
}

std::string NoloadDrive(const NoloadData& d, const BenchDrives& drives) {
  std::string why;
  const std::string drive = TellDrive(d.paths.front(), d.drive, d.drive_line, "motor_set", d.motor_set, drives, &why);
  if (!drive.empty()) return drive;
  if (drives.Has("left") && drives.Has("right") && drives.names.size() == 2) {
    throw InputError(d.paths.front(), 0, 0, "motor_set",
                     "unknown motor set '" + d.motor_set + "' (Set_A or Set_B; or pass --drive)");
  }
  throw InputError(d.paths.front(), 0, 0, "drive", why + "; or pass --drive");
}

bool FitNoload(const NoloadData& d, const NoloadFitOptions& options, NoloadFit* out, std::string* why) {
  NoloadFit r;
  const std::size_t n = d.current_A.size();
  const double Ra = d.armature_resistance_ohm;
  std::vector<std::size_t> nonzero;
  for (std::size_t i = 0; i < n; ++i) {
    if (d.wheel_speed_radps[i] == 0.0) {
      r.warnings.push_back(d.paths[d.file[i]] + ":" + std::to_string(d.line[i]) +
                           ": wheel speed 0 (stalled wheel) left out of the no-load fits");
    } else {
      nonzero.push_back(i);
    }
  }
  for (int dir : {+1, -1}) {
    std::vector<std::size_t> idx;
    for (std::size_t i : nonzero) {
      if (dir * d.wheel_speed_radps[i] > 0) idx.push_back(i);
    }
    if (idx.empty()) continue;
    std::vector<double> w, I;
    for (std::size_t i : idx) {
      w.push_back(d.wheel_speed_radps[i]);
      I.push_back(d.current_A[i]);
    }
    const std::size_t distinct = std::set<double>(w.begin(), w.end()).size();
    if (idx.size() <= 3 || distinct < 3) {
      throw InputError(d.paths[d.file[idx.front()]], 0, 0, "wheel_speed_radps",
                       std::string(dir > 0 ? "forward" : "reverse") + " points of " + d.motor_set + ": " +
                           std::to_string(idx.size()) + " points at " + std::to_string(distinct) +
                           " distinct speeds; the quadratic I0(w) needs at least 4 points at 3 speeds");
    }
    for (std::size_t i : idx) {
      if (dir * d.current_A[i] <= 0) {
        r.warnings.push_back(d.paths[d.file[i]] + ":" + std::to_string(d.line[i]) + ": key 'current_A': " +
                             FormatNumber(d.current_A[i]) + " A at " + FormatNumber(d.wheel_speed_radps[i]) +
                             " rad/s has the wrong sign for a no-load current (kept in the robust fit)");
      }
    }
    DirectionFit f;
    f.direction = dir;
    f.index = idx;
    if (!FitPolynomial(w, I, 3, 0, options.fit, &f.fit, why)) return false;
    for (std::size_t i : idx) {
      const double v = d.voltage_V[i], c = d.current_A[i], s = d.wheel_speed_radps[i];
      const double p = v * c - c * c * Ra;
      f.friction_power_W.push_back(p);
      f.friction_torque_Nm.push_back(p / s);
      if (std::fabs(p) > std::fabs(f.max_friction_power_W)) {
        f.max_friction_power_W = p;
        f.speed_at_max_power_radps = s;
      }
    }
    (dir > 0 ? r.forward : r.reverse) = std::move(f);
  }
  if (!r.forward && !r.reverse) {
    throw InputError(d.paths.front(), 0, 0, "wheel_speed_radps", "no point with a nonzero wheel speed");
  }

  std::vector<double> w, y;
  for (std::size_t i : nonzero) {
    w.push_back(d.wheel_speed_radps[i]);
    y.push_back(d.voltage_V[i] - d.current_A[i] * Ra);
  }
  r.torque_constant_index = nonzero;
  r.back_emf_V = y;
  if (!FitPolynomial(w, y, 1, 1, options.torque_constant_fit, &r.torque_constant, why)) return false;
  const double Kt = r.torque_constant.coef[0], sKt = r.torque_constant.std[0];
  if (!(Kt > 0)) {
    if (why) *why = "fitted torque constant " + std::to_string(Kt) + " N m/A is not positive (speed sign convention?)";
    return false;
  }
  r.motor_torque_constant_Nm_per_A = Kt / d.gear_ratio;
  r.motor_torque_constant_std = sKt / d.gear_ratio;

  std::vector<double> ratio;
  for (auto* f : {&r.forward, &r.reverse}) {
    if (!*f) continue;
    DirectionFit& df = **f;
    df.torque_coef.resize(3);
    df.torque_std.resize(3);
    for (int k = 0; k < 3; ++k) {
      const double c = df.fit.coef[static_cast<std::size_t>(k)], sc = df.fit.std[static_cast<std::size_t>(k)];
      df.torque_coef[static_cast<std::size_t>(k)] = Kt * c;
      df.torque_std[static_cast<std::size_t>(k)] = std::hypot(Kt * sc, c * sKt);
    }
    for (std::size_t j = 0; j < df.index.size(); ++j) {
      const std::size_t i = df.index[j];
      const double denom = Kt * d.current_A[i] * d.wheel_speed_radps[i];
      if (denom != 0) ratio.push_back(df.friction_power_W[j] / denom - 1.0);
    }
  }
  if (!ratio.empty()) {
    std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2), ratio.end());
    r.power_balance_median = ratio[ratio.size() / 2];
  }
  *out = std::move(r);
  return true;
}

}  // namespace wmrid::calibration
