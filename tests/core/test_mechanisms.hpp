#pragma once
// Mechanisms built in the tests (independently of scenarios/ data files).
#include <cmath>
#include <random>

#include "core/mechanism.hpp"
#include "core/se3.hpp"

namespace lct::test {

inline Vec3 random_vec3(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vec3(u(rng), u(rng), u(rng));
}

inline Vec3 random_unit(std::mt19937& rng) {
  Vec3 v;
  do {
    v = random_vec3(rng, 1.0);
  } while (v.norm() < 0.1);
  return v.normalized();
}

inline SE3 random_pose(std::mt19937& rng, double angle, double translation) {
  Twist xi;
  xi.head<3>() = random_unit(rng) * std::uniform_real_distribution<double>(0.0, angle)(rng);
  xi.tail<3>() = random_vec3(rng, translation);
  return exp_se3(xi);
}

/// A random tree of n_joints revolute and prismatic joints (every third one
/// prismatic), parents drawn among the earlier links.
inline Mechanism random_tree(std::mt19937& rng, int n_joints) {
  Mechanism model;
  model.name = "random_tree";
  model.links.push_back({"base", -1, SE3::Identity(), LinkRole::kTracked});
  for (int j = 0; j < n_joints; ++j) {
    const int k = j + 1;
    Link link;
    link.name = "link" + std::to_string(k);
    link.parent = std::uniform_int_distribution<int>(0, k - 1)(rng);
    link.T_base_link_zero = random_pose(rng, 3.0, 0.3);
    model.links.push_back(link);
    Joint joint;
    joint.name = "joint" + std::to_string(j);
    if (j % 3 == 2) {
      joint.type = JointType::kPrismatic;
      joint.xi = prismatic_twist(random_unit(rng));
    } else {
      joint.type = JointType::kRevolute;
      joint.xi = revolute_twist(random_unit(rng), random_vec3(rng, 0.3));
    }
    model.joints.push_back(joint);
  }
  return model;
}

/// A serial chain of three revolute joints with non-parallel axes.
inline Mechanism three_joint_chain() {
  Mechanism model;
  model.name = "chain3";
  model.links.push_back({"base", -1, SE3::Identity(), LinkRole::kTracked});
  const Vec3 axes[3] = {Vec3::UnitZ(), Vec3::UnitY(), Vec3(1, 0, 1).normalized()};
  const Vec3 points[3] = {Vec3(0, 0, 0), Vec3(0.1, 0, 0.05), Vec3(0.2, 0.02, 0.05)};
  for (int j = 0; j < 3; ++j) {
    SE3 T = SE3::Identity();
    T.translation() = points[j];
    model.links.push_back({"l" + std::to_string(j + 1), j, T, LinkRole::kTracked});
    model.joints.push_back({"j" + std::to_string(j), JointType::kRevolute,
                            revolute_twist(axes[j], points[j])});
  }
  return model;
}

/// Slider-crank (one-cylinder engine) dimensions, metres. The crankshaft is
/// the base z axis through the origin, the cylinder axis is the base y axis.
struct SliderCrankDims {
  double crank = 0.03;  ///< crank radius r
  double rod = 0.10;    ///< connecting rod length l (crank pin to wrist pin)
  double axis_points[2] = {0.0, 0.04};  ///< piston-axis points, offsets from the wrist pin (m)
};

/// Links: block (root), crank, rod, piston. Zero configuration: crank pin at
/// (0, r, 0), wrist pin at (0, r + l, 0), everything along +y. Joints: crank
/// about z through the origin, rod about z through the crank pin, piston about
/// z through the wrist pin. Constraints: two points on the piston axis lie on
/// the cylinder axis (the base y axis).
inline Mechanism slider_crank(const SliderCrankDims& d = {}) {
  Mechanism model;
  model.name = "slider_crank";
  const Vec3 pin(0, d.crank, 0);
  const Vec3 wrist(0, d.crank + d.rod, 0);
  auto at = [](const Vec3& p) {
    SE3 T = SE3::Identity();
    T.translation() = p;
    return T;
  };
  model.links.push_back({"block", -1, SE3::Identity(), LinkRole::kStaticOccluder});
  model.links.push_back({"crank", 0, SE3::Identity(), LinkRole::kTracked});
  model.links.push_back({"rod", 1, at(pin), LinkRole::kTracked});
  model.links.push_back({"piston", 2, at(wrist), LinkRole::kTracked});
  model.joints.push_back({"crank", JointType::kRevolute, revolute_twist(Vec3::UnitZ(), Vec3::Zero())});
  model.joints.push_back({"rod", JointType::kRevolute, revolute_twist(Vec3::UnitZ(), pin)});
  model.joints.push_back({"piston", JointType::kRevolute, revolute_twist(Vec3::UnitZ(), wrist)});
  for (int i = 0; i < 2; ++i) {
    Constraint c;
    c.name = "piston_axis_" + std::to_string(i);
    c.type = ConstraintType::kPointOnLine;
    c.link_a = 3;
    c.p_a = Vec3(0, d.axis_points[i], 0);  // in the piston frame (origin at the wrist pin)
    c.link_b = 0;
    c.line_b = PluckerLine::from_point_direction(Vec3::Zero(), Vec3::UnitY());
    model.constraints.push_back(c);
  }
  return model;
}

/// Closed form of the slider-crank: for crank angle φ (about +z from +y), the
/// crank pin is at r(−sin φ, cos φ); the wrist pin at (0, y) on the cylinder
/// axis, y = r cos φ + sqrt(l² − r² sin² φ). The rod's absolute angle ψ (from
/// +y, about +z) makes the wrist pin's x vanish, −r sin φ − l sin ψ = 0, so
/// sin ψ = −r sin φ / l; joint angles are relative: θ_rod = ψ − φ,
/// θ_piston = −ψ (the piston stays aligned with the cylinder).
inline Vec3 slider_crank_closed_form(const SliderCrankDims& d, double phi) {
  const double psi = -std::asin(d.crank * std::sin(phi) / d.rod);
  return Vec3(phi, psi - phi, -psi);
}

/// Two-stage planar scissor (lazy tongs) in the base x-y plane, bars of
/// half-length a crossing at their midpoints. Zero configuration: half-angle
/// α0 = 45° (bars at ±α0 to the x axis). Links: base, A0 (about z at the
/// origin, the first crossing), B0 (about z at the origin, relative to A0),
/// A1 (about z at A0's right end), B1 (about z at B0's right end).
/// Constraints: the midpoints of A1 and B1 coincide (point on point), and
/// A1's midpoint lies on the base x axis (the midline, point on line).
struct ScissorDims {
  double half_length = 0.05;            ///< a (m)
  double alpha0 = 45.0 * M_PI / 180.0;  ///< half-angle at θ = 0 (rad)
};

inline Mechanism scissor(const ScissorDims& d = {}) {
  const double a = d.half_length;
  const double c = std::cos(d.alpha0);
  const double s = std::sin(d.alpha0);
  Mechanism model;
  model.name = "scissor2";
  model.planar = true;
  model.links.push_back({"base", -1, SE3::Identity(), LinkRole::kHidden});
  model.links.push_back({"A0", 0, SE3::Identity(), LinkRole::kTracked});
  model.links.push_back({"B0", 1, SE3::Identity(), LinkRole::kTracked});
  model.links.push_back({"A1", 1, SE3::Identity(), LinkRole::kTracked});
  model.links.push_back({"B1", 2, SE3::Identity(), LinkRole::kTracked});
  model.joints.push_back({"A0", JointType::kRevolute, revolute_twist(Vec3::UnitZ(), Vec3::Zero())});
  model.joints.push_back({"B0", JointType::kRevolute, revolute_twist(Vec3::UnitZ(), Vec3::Zero())});
  model.joints.push_back({"A1", JointType::kRevolute, revolute_twist(Vec3::UnitZ(), Vec3(a * c, a * s, 0))});
  model.joints.push_back({"B1", JointType::kRevolute, revolute_twist(Vec3::UnitZ(), Vec3(a * c, -a * s, 0))});
  const Vec3 mid1(2 * a * c, 0, 0);  // the second crossing, in base (= link) coordinates at θ = 0
  Constraint cross;
  cross.name = "crossing_1";
  cross.type = ConstraintType::kPointOnPoint;
  cross.link_a = 3;
  cross.p_a = mid1;
  cross.link_b = 4;
  cross.p_b = mid1;
  model.constraints.push_back(cross);
  Constraint midline;
  midline.name = "midline_1";
  midline.link_a = 3;
  midline.p_a = mid1;
  midline.link_b = 0;
  midline.line_b = PluckerLine::from_point_direction(Vec3::Zero(), Vec3::UnitX());
  model.constraints.push_back(midline);
  return model;
}

/// Closed form of the scissor at half-angle α (rad): A0 at absolute angle α,
/// B0 at −α, A1 at −α, B1 at α; relative joint angles (θ_A0, θ_B0, θ_A1, θ_B1)
/// = (α − α0, −2(α − α0), −2(α − α0), 2(α − α0)). The far end of A1 is at
/// (3a cos α, −a sin α).
inline Eigen::Vector4d scissor_closed_form(const ScissorDims& d, double alpha) {
  const double e = alpha - d.alpha0;
  return Eigen::Vector4d(e, -2 * e, -2 * e, 2 * e);
}

}  // namespace lct::test
