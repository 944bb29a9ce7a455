#pragma once
/// Constraint rows of a mechanism (eq. 11-12 of the reference paper), 3 per
/// constraint, in metres, evaluated at the configuration of the last
/// forward_kinematics call:
/// - point on line: p_world × n_world − m_world, the point p_a of link_a
///   against the line of link_b moved to the world (3 rows, rank 2);
/// - point on point: p_a,world − p_b,world (3 rows, rank 3).
#include "core/kinematics.hpp"
#include "core/mechanism.hpp"

namespace lct {

/// Number of constraint rows: 3 per constraint.
inline int constraint_rows(const Mechanism& model) {
  return 3 * static_cast<int>(model.constraints.size());
}

/// Stacked residuals r (constraint_rows × 1, m). Throws std::logic_error when r
/// has the wrong size. No allocation.
void constraint_residual(const Mechanism& model, const ChainData& data, Eigen::Ref<VecX> r);

/// d r / d χ (constraint_rows × (6 + n)) for χ = (δξ_base, δθ) as in
/// point_jacobian: both the constrained point and the line (or second point)
/// move with their links. Throws std::logic_error on a size mismatch. No allocation.
void constraint_jacobian(const Mechanism& model, const ChainData& data, Eigen::Ref<MatX> J);

/// The constraint deviation of DESIGN.md (m): the largest distance of a
/// constrained point from its line, or between the two points of a
/// point-on-point constraint, over all constraints; 0 without constraints.
double constraint_deviation(const Mechanism& model, const ChainData& data);

}  // namespace lct
