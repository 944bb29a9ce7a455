#include "core/se3.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace lct {
namespace {

/// Below this rotation angle (rad) the Rodrigues coefficients use their Taylor
/// series; the truncation error there is below θ⁶/5040 < 1e-27.
constexpr double kSmallAngle = 1e-4;

/// Coefficients A = sin θ/θ, B = (1 − cos θ)/θ², C = (θ − sin θ)/θ³.
struct RodriguesCoefficients {
  double a;
  double b;
  double c;
};

RodriguesCoefficients rodrigues_coefficients(double theta_sq) {
  if (theta_sq < kSmallAngle * kSmallAngle) {
    return {1.0 - theta_sq / 6.0 + theta_sq * theta_sq / 120.0,
            0.5 - theta_sq / 24.0 + theta_sq * theta_sq / 720.0,
            1.0 / 6.0 - theta_sq / 120.0 + theta_sq * theta_sq / 5040.0};
  }
  const double theta = std::sqrt(theta_sq);
  const double s = std::sin(theta);
  const double half_s = std::sin(0.5 * theta);
  return {s / theta, 2.0 * half_s * half_s / theta_sq, (theta - s) / (theta_sq * theta)};
}

std::string vec_text(const Vec3& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

}  // namespace

Mat3 hat(const Vec3& omega) {
  Mat3 m;
  m << 0.0, -omega.z(), omega.y(),  //
      omega.z(), 0.0, -omega.x(),   //
      -omega.y(), omega.x(), 0.0;
  return m;
}

Mat4 hat(const Twist& xi) {
  Mat4 m = Mat4::Zero();
  m.topLeftCorner<3, 3>() = hat(Vec3(xi.head<3>()));
  m.topRightCorner<3, 1>() = xi.tail<3>();
  return m;
}

Vec3 vee(const Mat3& omega_hat) {
  return 0.5 * Vec3(omega_hat(2, 1) - omega_hat(1, 2), omega_hat(0, 2) - omega_hat(2, 0),
                    omega_hat(1, 0) - omega_hat(0, 1));
}

Twist vee(const Mat4& xi_hat) {
  Twist xi;
  xi.head<3>() = vee(Mat3(xi_hat.topLeftCorner<3, 3>()));
  xi.tail<3>() = xi_hat.topRightCorner<3, 1>();
  return xi;
}

Mat3 exp_so3(const Vec3& omega) {
  const RodriguesCoefficients k = rodrigues_coefficients(omega.squaredNorm());
  const Mat3 w = hat(omega);
  return Mat3::Identity() + k.a * w + k.b * (w * w);
}

SE3 exp_se3(const Twist& xi) {
  const Vec3 omega = xi.head<3>();
  const Vec3 v = xi.tail<3>();
  const RodriguesCoefficients k = rodrigues_coefficients(omega.squaredNorm());
  const Mat3 w = hat(omega);
  const Mat3 w2 = w * w;
  SE3 T;
  T.linear() = Mat3::Identity() + k.a * w + k.b * w2;
  // V v = v + B ω × v + C ω × (ω × v), without forming V.
  const Vec3 wv = omega.cross(v);
  T.translation() = v + k.b * wv + k.c * omega.cross(wv);
  T.makeAffine();
  return T;
}

Vec3 log_so3(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 qv = q.vec();
  const double s = qv.norm();
  if (s < 1e-12) {
    // θ = 2 atan2(s, w) ≈ 2 s / w; the error is O(s³).
    return (2.0 / q.w()) * qv;
  }
  const double theta = 2.0 * std::atan2(s, q.w());
  return (theta / s) * qv;
}

Twist log_se3(const SE3& T) {
  const Vec3 omega = log_so3(T.linear());
  const double theta_sq = omega.squaredNorm();
  double d;  // coefficient of ω^² in V⁻¹
  if (theta_sq < kSmallAngle * kSmallAngle) {
    d = 1.0 / 12.0 + theta_sq / 720.0 + theta_sq * theta_sq / 30240.0;
  } else {
    const RodriguesCoefficients k = rodrigues_coefficients(theta_sq);
    d = (1.0 - k.a / (2.0 * k.b)) / theta_sq;
  }
  const Vec3 t = T.translation();
  const Vec3 wt = omega.cross(t);
  Twist xi;
  xi.head<3>() = omega;
  xi.tail<3>() = t - 0.5 * wt + d * omega.cross(wt);
  return xi;
}

Mat6 adjoint(const SE3& T) {
  const Mat3 R = T.linear();
  Mat6 ad = Mat6::Zero();
  ad.topLeftCorner<3, 3>() = R;
  ad.bottomRightCorner<3, 3>() = R;
  ad.bottomLeftCorner<3, 3>() = hat(Vec3(T.translation())) * R;
  return ad;
}

Twist adjoint_apply(const SE3& T, const Twist& xi) {
  const Vec3 r_omega = T.linear() * xi.head<3>();
  Twist out;
  out.head<3>() = r_omega;
  out.tail<3>() = T.linear() * xi.tail<3>() + T.translation().cross(r_omega);
  return out;
}

Twist revolute_twist(const Vec3& axis, const Vec3& point) {
  const double len = axis.norm();
  if (!axis.allFinite() || !(len > 0.0)) {
    throw InputError("revolute_twist: axis " + vec_text(axis) +
                     ": expected a finite, non-zero rotation axis");
  }
  if (!point.allFinite()) {
    throw InputError("revolute_twist: point " + vec_text(point) + ": expected finite coordinates");
  }
  const Vec3 omega = axis / len;
  Twist xi;
  xi.head<3>() = omega;
  xi.tail<3>() = -omega.cross(point);
  return xi;
}

Twist prismatic_twist(const Vec3& direction) {
  const double len = direction.norm();
  if (!direction.allFinite() || !(len > 0.0)) {
    throw InputError("prismatic_twist: direction " + vec_text(direction) +
                     ": expected a finite, non-zero direction");
  }
  Twist xi;
  xi.head<3>().setZero();
  xi.tail<3>() = direction / len;
  return xi;
}

Mat3 rotation_from_rpy(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 rpy_from_rotation(const Mat3& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = cos p sin r, R(2,2) = cos p cos r,
  // R(1,0) = sin y cos p, R(0,0) = cos y cos p.
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  if (cp < 1e-12) {
    // cos p = 0: only yaw - roll (pitch +pi/2) or yaw + roll (-pi/2) is defined; roll = 0.
    return Vec3(0.0, pitch, std::atan2(-R(0, 1), R(1, 1)));
  }
  return Vec3(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

SE3 nearest_rigid(const SE3& T) {
  SE3 out = SE3::Identity();
  out.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  out.translation() = T.translation();
  return out;
}

}  // namespace lct
