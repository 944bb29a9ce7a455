#pragma once
/// Twists and rigid motions, eq. 1-2 of the reference paper.
///
/// Convention: a twist ξ = (ω, v) has the ROTATION FIRST (lct::Twist). Its
/// matrix form is ξ^ = [ω^ v; 0 0]. Angles in radians, translations in metres.
#include "core/types.hpp"

namespace lct {

/// ω^: the skew-symmetric matrix with ω^ x = ω × x.
Mat3 hat(const Vec3& omega);

/// ξ^ = [ω^ v; 0 0] (eq. 2) for ξ = (ω, v).
Mat4 hat(const Twist& xi);

/// Inverse of hat for so(3): the vector ω of a skew-symmetric matrix. Only the
/// skew part of the argument is used.
Vec3 vee(const Mat3& omega_hat);

/// Inverse of hat for se(3): ξ = (ω, v) of a 4×4 twist matrix.
Twist vee(const Mat4& xi_hat);

/// exp(ω^) by the Rodrigues formula: R = I + (sin θ/θ) ω^ + ((1 − cos θ)/θ²) ω^²,
/// θ = |ω| (rad); Taylor series of the coefficients when θ < 1e-4.
Mat3 exp_so3(const Vec3& omega);

/// exp(ξ^) in closed form (eq. 1-2, Rodrigues): R = exp_so3(ω),
/// t = V v with V = I + ((1 − cos θ)/θ²) ω^ + ((θ − sin θ)/θ³) ω^², θ = |ω|.
/// The angle is folded into the twist: exp(θ ξ^) = exp_se3(θ * xi). Pure
/// translation (ω = 0) gives t = v. Taylor branch for θ < 1e-4.
SE3 exp_se3(const Twist& xi);

/// log of a rotation: ω with exp_so3(ω) = R and |ω| ≤ π (rad). Computed via the
/// unit quaternion (accurate at small angles and near π). R must be a rotation.
Vec3 log_so3(const Mat3& R);

/// log of a rigid motion: ξ = (ω, v) with exp_se3(ξ) = T and |ω| ≤ π;
/// ω = log_so3(R), v = V⁻¹ t with
/// V⁻¹ = I − ½ ω^ + (1/θ²)(1 − (θ sin θ)/(2(1 − cos θ))) ω^².
Twist log_se3(const SE3& T);

/// The rigid motion nearest to a nearly rigid T: R projected back onto SO(3)
/// through its normalised quaternion, t kept. Products of many small motions
/// (a tracker's base pose updated every iteration for hundreds of frames)
/// drift off SO(3) by rounding; this removes the drift (|RᵀR − I| ~ 1e-16).
SE3 nearest_rigid(const SE3& T);

/// Roll-pitch-yaw angles (rad) as used by poses, mesh transforms and URDF:
/// R = Rz(yaw) Ry(pitch) Rx(roll), rpy = (roll, pitch, yaw).
Mat3 rotation_from_rpy(const Vec3& rpy);
/// The inverse of rotation_from_rpy for a rotation matrix: pitch in
/// [-π/2, π/2], roll and yaw in (-π, π]. At pitch = ±π/2 (gimbal lock) roll
/// is 0 and yaw carries the whole rotation about the vertical.
Vec3 rpy_from_rotation(const Mat3& R);

/// The 6×6 adjoint for ξ = (ω, v): Ad_T = [R 0; t^R R], so that
/// (Ad_T ξ)^ = T ξ^ T⁻¹ and exp(Ad_T ξ) = T exp(ξ) T⁻¹.
Mat6 adjoint(const SE3& T);

/// Adjoint applied to a twist without forming the 6×6 matrix: (Rω, Rv + t × Rω).
Twist adjoint_apply(const SE3& T, const Twist& xi);

/// Twist of a revolute joint (eq. 2): ξ = (ω, −ω × q) for the unit axis ω
/// through the point q (metres). The axis is normalised; throws InputError
/// when it is zero-length or non-finite, or q is non-finite.
Twist revolute_twist(const Vec3& axis, const Vec3& point);

/// Twist of a prismatic joint: ξ = (0, d/|d|). Throws InputError when d is
/// zero-length or non-finite.
Twist prismatic_twist(const Vec3& direction);

/// Velocity of a point x under the twist ξ: ω × x + v (m per unit of the
/// joint value).
inline Vec3 twist_velocity(const Twist& xi, const Vec3& x) {
  return xi.head<3>().cross(x) + xi.tail<3>();
}

}  // namespace lct
