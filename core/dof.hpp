#pragma once
/// Degrees of freedom of a mechanism (DESIGN.md "DOF"): Grübler's count
/// (eq. 10 of the reference paper) and the numeric DOF from the rank of the
/// constraint Jacobian.
#include <string>
#include <vector>

#include "core/mechanism.hpp"
#include "core/types.hpp"

namespace lct {

/// One term of the count: a joint or a constraint counted as a joint.
struct GrueblerTerm {
  std::string name;   ///< joint or constraint name
  std::string kind;   ///< "revolute", "prismatic", "point-on-line", "point-on-point"
  int f_spatial = 0;  ///< freedom of the joint in space
  int f_planar = 0;   ///< freedom of the joint in the plane
};

struct GrueblerCount {
  int moving_links = 0;  ///< N: all links but the root
  int joints = 0;        ///< g: joints plus constraints (each counted as a joint)
  int spatial = 0;       ///< F = 6N − Σ(6 − f_i)
  int planar = 0;        ///< F = 3N − Σ(3 − f_i)
  std::vector<GrueblerTerm> terms;

  /// The arithmetic, e.g. "F = 6*3 - (5 + 5 + 5 + 2 + 2) = 18 - 19 = -1".
  std::string spatial_arithmetic() const;
  std::string planar_arithmetic() const;
};

/// Eq. 10, F = 6N − Σ_{i=1..g}(6 − f_i) (planar: 3 instead of 6), with N the
/// moving links; revolute and prismatic joints have f = 1, a point-on-line
/// constraint is a joint with f = 4 (planar 2), a point-on-point constraint
/// one with f = 3 (planar 1). Only right when the constraints are independent.
GrueblerCount gruebler_count(const Mechanism& model);

struct NumericDof {
  int joints = 0;      ///< n
  int rank = 0;        ///< rank of the constraint Jacobian in the joint columns
  int dof = 0;         ///< n − rank
  double tolerance = 0.0;  ///< singular values above this count towards the rank
  VecX singular_values;    ///< of the constraint Jacobian's joint columns, descending
};

/// Relative rank tolerance of numeric_dof: σ counts when σ > kDofRankTolerance · σ_max.
inline constexpr double kDofRankTolerance = 1e-9;

/// The numeric DOF at `state`: n minus the rank of the constraint Jacobian
/// (constraint_jacobian, m/rad) restricted to the joint columns, i.e. with the
/// base held fixed. The rank counts the singular values (JacobiSVD) greater
/// than tolerance = 1e-9 · σ_max (tolerance 0, rank 0 when the Jacobian is
/// zero or there are no constraints). Only meaningful at a regular (assembled,
/// non-singular) configuration. Throws InputError on a bad state or model.
NumericDof numeric_dof(const Mechanism& model, const State& state);

}  // namespace lct
