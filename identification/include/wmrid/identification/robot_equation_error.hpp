// Equation-error identification of the base parameters of any robot description, over the generic
// inverse dynamics (models/robot/regressor.hpp): at every sample k
//
//   r_k = RequiredGeneralisedForce(theta(beta); q_k, u_k, u_dot_k) - MotorGeneralisedForce(theta(beta); q_k, u_k, I_k)
//
// one row per independent speed (the rows no motor acts on included: there the required force is
// zero), theta(beta) the description with the base parameters beta (DescriptionFromBase), the
// motors' K_t and no-load curves held at the description (the calibration's). Unweighted least
// squares (Ceres, autodiff through the model); the samples are (q, u, u_dot, current) as given:
// how they are conditioned from a log is the caller's.
//
// Not (yet) here: the run-log reader for any description, the held-input discretisation of
// DESIGN.md §9, instruments, the noise model and the sandwich covariance of the CONCIC III
// pipeline (identify.hpp); std is the plain Gauss-Newton sigma from the residual variance.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "wmrid/identification/base_parameters.hpp"
#include "wmrid/models/robot/assembly.hpp"

namespace wmrid::id {

struct RobotSample {
  robot::Configuration<double> q;
  robot::Vec4<double> u = robot::Vec4<double>::Zero();      // independent speeds
  robot::Vec4<double> u_dot = robot::Vec4<double>::Zero();
  robot::MotorVec<double> current_A = robot::MotorVec<double>::Zero();
};

struct RobotEquationErrorRequest {
  BaseParameterRequest base;          // the reference description (start values, held parameters)
  std::vector<RobotSample> samples;
  int samples_per_block = 100;        // samples per residual block (one model assembly each)
  int max_iterations = 50;
};

struct RobotEquationErrorResult {
  BaseParameterResult base;           // the base parameters estimated (names, combinations)
  std::vector<double> value, std;     // per base parameter
  std::vector<bool> held;             // held at the description: a combination of massless wheels'
                                      // parameters (the model leaves massless wheels out)
  bool usable = false;                // Ceres Summary::IsSolutionUsable
  int iterations = 0;
  double rms_residual = 0;            // [N or N m]
};

// Throws std::invalid_argument for a description the model cannot assemble or no samples.
RobotEquationErrorResult IdentifyRobotEquationError(const RobotEquationErrorRequest& request);

}  // namespace wmrid::id
