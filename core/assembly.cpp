#include "core/assembly.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/constraints.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"

namespace lct {
namespace {

void check_inputs(const Mechanism& model, const SE3& T_world_base,
                  const std::vector<int>& driving_joints, const VecX& driving_values,
                  const VecX& initial_theta, const AssemblyOptions& options) {
  const int n = model.num_joints();
  if (initial_theta.size() != n) {
    throw InputError("assemble: initial_theta has " + std::to_string(initial_theta.size()) +
                     " values, mechanism '" + model.name + "' has " + std::to_string(n) +
                     " joints");
  }
  if (!initial_theta.allFinite()) throw InputError("assemble: initial_theta has non-finite values");
  if (static_cast<Eigen::Index>(driving_joints.size()) != driving_values.size()) {
    throw InputError("assemble: " + std::to_string(driving_joints.size()) +
                     " driving joints but " + std::to_string(driving_values.size()) +
                     " driving values");
  }
  if (!driving_values.allFinite()) throw InputError("assemble: driving_values has non-finite values");
  if (!T_world_base.matrix().allFinite()) throw InputError("assemble: T_world_base is non-finite");
  std::vector<char> seen(n, 0);
  for (std::size_t i = 0; i < driving_joints.size(); ++i) {
    const int j = driving_joints[i];
    if (j < 0 || j >= n) {
      throw InputError("assemble: driving_joints[" + std::to_string(i) + "] = " +
                       std::to_string(j) + " is outside 0.." + std::to_string(n - 1));
    }
    if (seen[j]) {
      throw InputError("assemble: driving_joints[" + std::to_string(i) + "] = " +
                       std::to_string(j) + " is listed twice");
    }
    seen[j] = 1;
  }
  if (!(options.tolerance_m > 0.0) || options.max_iterations < 1 ||
      !(options.max_continuation_step >= 0.0) || options.max_step_halvings < 0) {
    throw InputError(
        "assemble: options: expected tolerance_m > 0, max_iterations >= 1, "
        "max_continuation_step >= 0, max_step_halvings >= 0");
  }
}

/// Newton solve of the free joints at fixed driving values; returns false
/// (with `why`) when the deviation cannot be brought to the tolerance.
struct NewtonSolver {
  const Mechanism& model;
  const AssemblyOptions& options;
  std::vector<int> free_joints;
  ChainData data;
  VecX r;
  MatX J;
  MatX J_free;
  int iterations = 0;

  NewtonSolver(const Mechanism& m, const AssemblyOptions& o, std::vector<int> free)
      : model(m),
        options(o),
        free_joints(std::move(free)),
        data(make_chain_data(m)),
        r(constraint_rows(m)),
        J(constraint_rows(m), 6 + m.num_joints()),
        J_free(constraint_rows(m), static_cast<Eigen::Index>(free_joints.size())) {}

  double evaluate(const State& s) {
    forward_kinematics(model, s, data);
    constraint_residual(model, data, r);
    return constraint_deviation(model, data);
  }

  /// One damped Gauss-Newton step on the free joints; false (state
  /// unchanged) when no fraction of it reduces |r|.
  bool step(State& s, double& deviation) {
    ++iterations;
    constraint_jacobian(model, data, J);
    for (std::size_t c = 0; c < free_joints.size(); ++c) J_free.col(c) = J.col(6 + free_joints[c]);
    const Eigen::CompleteOrthogonalDecomposition<MatX> cod(J_free);
    const VecX delta = -cod.solve(r);
    const double norm0 = r.norm();
    const VecX theta0 = s.theta;
    double scale = 1.0;
    for (int h = 0; h <= options.max_step_halvings; ++h, scale *= 0.5) {
      for (std::size_t c = 0; c < free_joints.size(); ++c) {
        s.theta[free_joints[c]] = theta0[free_joints[c]] + scale * delta[c];
      }
      const double dev = evaluate(s);
      if (r.norm() < norm0) {
        deviation = dev;
        return true;
      }
    }
    s.theta = theta0;
    deviation = evaluate(s);
    return false;
  }

  bool solve(State& s, double& deviation, std::string& why) {
    deviation = evaluate(s);
    for (int it = 0; it < options.max_iterations; ++it) {
      if (deviation <= options.tolerance_m) {
        // Polish: one more step, kept only when it lowers the residual, so the
        // result sits at rounding level rather than just under the tolerance.
        if (!free_joints.empty()) {
          const VecX before = s.theta;
          const double deviation_before = deviation;
          if (step(s, deviation) && deviation > deviation_before) {
            s.theta = before;
            deviation = evaluate(s);
          }
        }
        return true;
      }
      if (free_joints.empty()) {
        why = "no free joints left to meet the constraints";
        return false;
      }
      if (!step(s, deviation)) {
        std::ostringstream os;
        os << "the constraint residual stalls at " << deviation
           << " m (a least-squares minimum that is not an assembly: the driving values are "
              "probably outside the mechanism's range)";
        why = os.str();
        return false;
      }
    }
    if (deviation <= options.tolerance_m) return true;
    std::ostringstream os;
    os << "no convergence in " << options.max_iterations << " iterations, deviation "
       << deviation << " m";
    why = os.str();
    return false;
  }
};

}  // namespace

AssemblyResult assemble(const Mechanism& model, const SE3& T_world_base,
                        const std::vector<int>& driving_joints, const VecX& driving_values,
                        const VecX& initial_theta, const AssemblyOptions& options) {
  validate(model);
  check_inputs(model, T_world_base, driving_joints, driving_values, initial_theta, options);
  const int n = model.num_joints();
  std::vector<char> driven(n, 0);
  for (int j : driving_joints) driven[j] = 1;
  std::vector<int> free_joints;
  for (int j = 0; j < n; ++j) {
    if (!driven[j]) free_joints.push_back(j);
  }
  NewtonSolver solver(model, options, free_joints);

  VecX start(driving_joints.size());
  for (std::size_t i = 0; i < driving_joints.size(); ++i) start[i] = initial_theta[driving_joints[i]];
  const double travel = (driving_values - start).cwiseAbs().maxCoeff();
  const int steps =
      (options.max_continuation_step > 0.0 && driving_values.size() > 0)
          ? std::max(1, static_cast<int>(std::ceil(travel / options.max_continuation_step)))
          : 1;

  AssemblyResult result;
  result.state.T_world_base = T_world_base;
  result.state.theta = initial_theta;
  for (int k = 1; k <= steps; ++k) {
    // The last step sets the driving values exactly (no rounding of start + travel).
    const VecX target = k == steps ? driving_values
                                   : VecX(start + (driving_values - start) * (double(k) / steps));
    for (std::size_t i = 0; i < driving_joints.size(); ++i) {
      result.state.theta[driving_joints[i]] = target[i];
    }
    std::string why;
    const bool ok = solver.solve(result.state, result.residual_m, why);
    result.iterations = solver.iterations;
    if (!ok) {
      std::ostringstream os;
      os << "assembly of '" << model.name << "' failed at continuation step " << k << " of "
         << steps << ": " << why;
      result.message = os.str();
      result.converged = false;
      return result;
    }
  }
  result.converged = true;
  std::ostringstream os;
  os << "assembled '" << model.name << "' to " << result.residual_m << " m in "
     << result.iterations << " iterations (" << steps << " continuation steps)";
  result.message = os.str();
  return result;
}

}  // namespace lct
