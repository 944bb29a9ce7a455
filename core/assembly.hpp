#pragma once
/// Ground-truth assembly of a constrained mechanism: set the driving joints,
/// solve the other joints so that every constraint (eq. 11) holds to
/// 1e-12 m. Deterministic: the result depends only on the arguments, never
/// on earlier calls, so frames can be computed in any order or in shards.
#include <string>
#include <vector>

#include "core/mechanism.hpp"
#include "core/types.hpp"

namespace lct {

struct AssemblyOptions {
  /// Converged when the constraint deviation is at most this (m).
  double tolerance_m = 1e-12;
  /// Newton iterations allowed per continuation step.
  int max_iterations = 100;
  /// The driving joints move from their values in initial_theta to the
  /// targets in equal steps of at most this size (rad, or m for prismatic
  /// joints), each solved from the previous one: the solution stays on the
  /// branch of initial_theta. 0 solves directly from initial_theta.
  double max_continuation_step = 5.0 * 3.14159265358979323846 / 180.0;
  /// Backtracking halvings of a Newton step before the solve stalls.
  int max_step_halvings = 30;
};

struct AssemblyResult {
  State state;                 ///< T_world_base as given, θ with the driving values set
  bool converged = false;      ///< constraint deviation ≤ tolerance_m
  double residual_m = 0.0;     ///< the constraint deviation reached (m)
  int iterations = 0;          ///< Newton iterations summed over continuation steps
  std::string message;         ///< what happened, e.g. why an assembly is unreachable
};

/// Fix θ[driving_joints[i]] = driving_values[i] and solve the remaining joints
/// by damped Gauss-Newton on the constraint residual (least-norm steps by a
/// complete orthogonal decomposition of the constraint Jacobian's free columns,
/// backtracking on the residual norm), starting from initial_theta and
/// following the driving values by continuation (AssemblyOptions). An
/// unreachable configuration gives converged = false and a message; bad sizes,
/// indices or non-finite numbers throw InputError.
AssemblyResult assemble(const Mechanism& model, const SE3& T_world_base,
                        const std::vector<int>& driving_joints, const VecX& driving_values,
                        const VecX& initial_theta, const AssemblyOptions& options = {});

}  // namespace lct
