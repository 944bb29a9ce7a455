#pragma once
/// Plücker lines L = (n, m), eq. 3 of the reference paper: n unit direction,
/// moment m = x' × n for any point x' on the line. A point x lies on L iff
/// x × n − m = 0. Lengths in metres.
#include "core/types.hpp"

namespace lct {

struct PluckerLine {
  Vec3 n = Vec3::UnitZ();  ///< unit direction
  Vec3 m = Vec3::Zero();   ///< moment m = x' × n

  /// The line through a and b (m): n = (b − a)/|b − a|, m = a × n. Throws
  /// InputError when a or b is non-finite or |b − a| < kMinDirectionNorm.
  static PluckerLine from_points(const Vec3& a, const Vec3& b);

  /// The line through p with direction d (normalised): n = d/|d|, m = p × n.
  /// Throws InputError when p or d is non-finite or |d| < kMinDirectionNorm.
  static PluckerLine from_point_direction(const Vec3& p, const Vec3& d);
};

/// Shortest direction vector accepted when building a line (m, or unitless
/// for a direction): anything shorter is treated as zero-length.
inline constexpr double kMinDirectionNorm = 1e-12;

/// The line expressed in frame b: n_b = R n_a, m_b = R m_a + t × (R n_a) for
/// T_b_a = (R, t), so that x_a ∈ L_a ⇔ T_b_a x_a ∈ L_b.
PluckerLine transform(const SE3& T_b_a, const PluckerLine& line_a);

/// Residual of eq. 3 / eq. 11: x × n − m (m). Its norm is the distance of x
/// from the line (n unit); its direction is perpendicular to n.
inline Vec3 residual(const PluckerLine& line, const Vec3& x) { return x.cross(line.n) - line.m; }

/// Distance of x from the line, |x × n − m| (m).
inline double distance(const PluckerLine& line, const Vec3& x) { return residual(line, x).norm(); }

/// The point of the line closest to the origin, n × m (m).
inline Vec3 point_on_line(const PluckerLine& line) { return line.n.cross(line.m); }

/// The point of the line closest to x: n × m + (x · n) n (m).
inline Vec3 closest_point(const PluckerLine& line, const Vec3& x) {
  return point_on_line(line) + x.dot(line.n) * line.n;
}

}  // namespace lct
