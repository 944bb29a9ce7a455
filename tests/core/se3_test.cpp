#include "core/se3.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/mechanism.hpp"
#include "tests/core/test_mechanisms.hpp"

using namespace lct;
using Catch::Matchers::Contains;

namespace {

Twist random_twist(std::mt19937& rng, double max_angle) {
  Twist xi;
  xi.head<3>() = test::random_unit(rng) *
                 std::uniform_real_distribution<double>(0.0, max_angle)(rng);
  xi.tail<3>() = test::random_vec3(rng, 0.5);
  return xi;
}

}  // namespace

TEST_CASE("hat and vee are inverse and hat(w) x = w cross x", "[se3]") {
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const Vec3 w = test::random_vec3(rng, 2.0);
    const Vec3 x = test::random_vec3(rng, 2.0);
    CHECK((hat(w) * x - w.cross(x)).norm() < 1e-15);
    CHECK((vee(hat(w)) - w).norm() == 0.0);
    const Twist xi = random_twist(rng, 3.0);
    CHECK((vee(hat(xi)) - xi).norm() == 0.0);
    CHECK(hat(xi)(3, 3) == 0.0);
  }
}

TEST_CASE("exp_se3 matches Eigen's matrix exponential of the 4x4 twist matrix", "[se3]") {
  std::mt19937 rng(2);
  for (int i = 0; i < 50; ++i) {
    const Twist xi = random_twist(rng, 3.1);
    const Mat4 expected = hat(xi).exp();
    const Mat4 got = exp_se3(xi).matrix();
    INFO("xi = " << xi.transpose());
    CHECK((got - expected).cwiseAbs().maxCoeff() < 1e-13);
  }
  // Pure translation: ω = 0.
  Twist xi = Twist::Zero();
  xi.tail<3>() = Vec3(0.1, -0.2, 0.3);
  CHECK((exp_se3(xi).matrix() - hat(xi).exp()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(exp_se3(Twist::Zero()).matrix() == Mat4::Identity());
}

TEST_CASE("exp_so3 is a rotation and equals the rotation block of exp_se3", "[se3]") {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Twist xi = random_twist(rng, 3.1);
    const Mat3 R = exp_so3(xi.head<3>());
    CHECK((R.transpose() * R - Mat3::Identity()).norm() < 1e-14);
    CHECK(std::abs(R.determinant() - 1.0) < 1e-14);
    CHECK((R - exp_se3(xi).linear()).norm() < 1e-15);
  }
}

TEST_CASE("exp_se3 near theta = 0 follows the series and is continuous at the branch", "[se3]") {
  std::mt19937 rng(4);
  for (double theta : {0.0, 1e-12, 1e-9, 1e-6, 9.9e-5, 1.01e-4, 1e-3}) {
    Twist xi;
    xi.head<3>() = test::random_unit(rng) * theta;
    xi.tail<3>() = test::random_vec3(rng, 1.0);
    const Mat4 X = hat(xi);
    // exp(X) = I + X + X²/2 + X³/6 + X⁴/24 + X⁵/120: the remainder is O(θ⁵ |v|) < 1e-16 here.
    const Mat4 X2 = X * X;
    const Mat4 series =
        Mat4::Identity() + X + X2 / 2.0 + X2 * X / 6.0 + X2 * X2 / 24.0 + X2 * X2 * X / 120.0;
    INFO("theta = " << theta);
    CHECK((exp_se3(xi).matrix() - series).cwiseAbs().maxCoeff() < 2e-16);
    CHECK((log_se3(exp_se3(xi)) - xi).norm() < 1e-15);
  }
}

TEST_CASE("log_se3 inverts exp_se3, including angles near pi", "[se3]") {
  std::mt19937 rng(5);
  for (int i = 0; i < 100; ++i) {
    const Twist xi = random_twist(rng, M_PI - 1e-6);
    const Twist back = log_se3(exp_se3(xi));
    INFO("xi = " << xi.transpose());
    CHECK((back - xi).norm() < 1e-9);
    // exp ∘ log = id on the group.
    const SE3 T = test::random_pose(rng, M_PI, 1.0);
    CHECK((exp_se3(log_se3(T)).matrix() - T.matrix()).cwiseAbs().maxCoeff() < 1e-12);
  }
  CHECK(log_se3(SE3::Identity()).norm() == 0.0);
}

TEST_CASE("adjoint: exp(Ad_T xi) = T exp(xi) T^-1 and Ad of a product", "[se3]") {
  std::mt19937 rng(6);
  for (int i = 0; i < 30; ++i) {
    const SE3 T = test::random_pose(rng, 3.0, 1.0);
    const SE3 U = test::random_pose(rng, 3.0, 1.0);
    const Twist xi = random_twist(rng, 2.0);
    const SE3 lhs = exp_se3(adjoint(T) * xi);
    const SE3 rhs = T * exp_se3(xi) * T.inverse();
    CHECK((lhs.matrix() - rhs.matrix()).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((hat(Twist(adjoint(T) * xi)) - T.matrix() * hat(xi) * T.inverse().matrix())
              .cwiseAbs()
              .maxCoeff() < 1e-13);
    CHECK((adjoint(T * U) - adjoint(T) * adjoint(U)).cwiseAbs().maxCoeff() < 1e-13);
    CHECK((adjoint_apply(T, xi) - adjoint(T) * xi).norm() < 1e-14);
    CHECK((adjoint(T.inverse()) * adjoint(T) - Mat6::Identity()).cwiseAbs().maxCoeff() < 1e-13);
  }
}

TEST_CASE("revolute and prismatic twists move points as joints do", "[se3]") {
  const Vec3 q(0.1, 0.2, -0.3);
  const Twist xi = revolute_twist(Vec3(0, 0, 2), q);  // axis is normalised
  CHECK(xi.head<3>() == Vec3::UnitZ());
  // Points on the axis stay put; others turn about it.
  CHECK((exp_se3(1.3 * xi) * (q + Vec3(0, 0, 0.7)) - (q + Vec3(0, 0, 0.7))).norm() < 1e-15);
  const Vec3 x = q + Vec3(0.5, 0, 0);
  const Vec3 x_turned = exp_se3(0.5 * M_PI * xi) * x;
  CHECK((x_turned - (q + Vec3(0, 0.5, 0))).norm() < 1e-15);

  const Twist slide = prismatic_twist(Vec3(0, 3, 4));
  CHECK((exp_se3(0.5 * slide) * x - (x + Vec3(0, 0.3, 0.4))).norm() < 1e-15);
}

TEST_CASE("joint twists reject zero and non-finite axes", "[se3][bad_input]") {
  CHECK_THROWS_AS(revolute_twist(Vec3::Zero(), Vec3::Zero()), InputError);
  CHECK_THROWS_WITH(revolute_twist(Vec3::Zero(), Vec3::Zero()),
                    Contains("revolute_twist: axis") && Contains("non-zero"));
  CHECK_THROWS_WITH(revolute_twist(Vec3(NAN, 0, 1), Vec3::Zero()), Contains("axis"));
  CHECK_THROWS_WITH(revolute_twist(Vec3::UnitZ(), Vec3(INFINITY, 0, 0)),
                    Contains("revolute_twist: point"));
  CHECK_THROWS_WITH(prismatic_twist(Vec3::Zero()), Contains("prismatic_twist: direction"));
  CHECK_THROWS_AS(prismatic_twist(Vec3(0, NAN, 0)), InputError);
}

TEST_CASE("retract keeps the base pose rigid over many updates", "[se3][kinematics]") {
  // A tracker applies a small base update every solver iteration for
  // hundreds of frames; the product must stay on SE(3) to rounding.
  lct::Mechanism model;
  model.name = "single";
  model.links.resize(1);
  lct::State state;
  state.theta.resize(0);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.02);
  lct::SE3 unnormalised = state.T_world_base;
  for (int i = 0; i < 20000; ++i) {
    lct::VecX delta(6);
    for (int k = 0; k < 6; ++k) delta[k] = n(rng);
    unnormalised = lct::exp_se3(delta) * unnormalised;
    state = lct::retract(state, delta);
  }
  const lct::Mat3 R = state.T_world_base.linear();
  CHECK((R.transpose() * R - lct::Mat3::Identity()).norm() < 1e-13);
  CHECK(R.determinant() == Approx(1.0).epsilon(1e-13));
  // The projection only removes rounding: the pose is the plain product's.
  CHECK((state.T_world_base.matrix() - unnormalised.matrix()).norm() < 1e-9);
}

TEST_CASE("nearest_rigid projects a drifted rotation back onto SO(3)", "[se3]") {
  lct::SE3 T = lct::exp_se3((lct::Twist() << 0.3, -0.2, 0.5, 0.1, 0.2, 0.3).finished());
  lct::SE3 drifted = T;
  drifted.linear() *= 1.0 + 1e-6;
  drifted.linear()(0, 1) += 2e-6;
  const lct::SE3 fixed = lct::nearest_rigid(drifted);
  CHECK((fixed.linear().transpose() * fixed.linear() - lct::Mat3::Identity()).norm() < 1e-14);
  CHECK((fixed.linear() - T.linear()).norm() < 1e-5);
  CHECK((fixed.translation() - T.translation()).norm() == 0.0);
}

TEST_CASE("rpy_from_rotation inverts rotation_from_rpy, also at gimbal lock", "[se3]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), half(-M_PI / 2 + 1e-6, M_PI / 2 - 1e-6);
  for (int i = 0; i < 200; ++i) {
    const Vec3 rpy(angle(rng), half(rng), angle(rng));
    const Mat3 R = rotation_from_rpy(rpy);
    // Independently: the product of the three elementary rotations as matrices.
    Mat3 Rx, Ry, Rz;
    Rx << 1, 0, 0, 0, std::cos(rpy.x()), -std::sin(rpy.x()), 0, std::sin(rpy.x()), std::cos(rpy.x());
    Ry << std::cos(rpy.y()), 0, std::sin(rpy.y()), 0, 1, 0, -std::sin(rpy.y()), 0, std::cos(rpy.y());
    Rz << std::cos(rpy.z()), -std::sin(rpy.z()), 0, std::sin(rpy.z()), std::cos(rpy.z()), 0, 0, 0, 1;
    CHECK((R - Rz * Ry * Rx).norm() < 1e-14);
    const Vec3 back = rpy_from_rotation(R);
    CHECK((back - rpy).norm() < 1e-9);
  }
  for (const double pitch : {M_PI / 2, -M_PI / 2}) {
    const Mat3 R = rotation_from_rpy(Vec3(0.4, pitch, -1.1));
    const Vec3 back = rpy_from_rotation(R);
    CHECK(back.x() == 0.0);
    CHECK(back.y() == Approx(pitch).margin(1e-12));
    CHECK((rotation_from_rpy(back) - R).norm() < 1e-12);
  }
}
