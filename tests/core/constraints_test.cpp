#include "core/constraints.hpp"

#include <catch2/catch.hpp>

#include "tests/throws_bug.hpp"
#include <random>

#include "core/error.hpp"
#include "tests/core/test_mechanisms.hpp"

using namespace lct;
using Catch::Matchers::Contains;

namespace {

/// A random tree with point-on-line and point-on-point constraints between
/// random links, the base included.
Mechanism constrained_tree(std::mt19937& rng) {
  Mechanism model = test::random_tree(rng, 13);
  std::uniform_int_distribution<int> link(0, 13);
  for (int i = 0; i < 8; ++i) {
    Constraint c;
    c.name = "c" + std::to_string(i);
    c.type = i % 3 == 2 ? ConstraintType::kPointOnPoint : ConstraintType::kPointOnLine;
    c.link_a = link(rng);
    do {
      c.link_b = i == 0 ? 0 : link(rng);
    } while (c.link_b == c.link_a);
    c.p_a = test::random_vec3(rng, 0.2);
    c.p_b = test::random_vec3(rng, 0.2);
    c.line_b = PluckerLine::from_point_direction(test::random_vec3(rng, 0.2), test::random_unit(rng));
    model.constraints.push_back(c);
  }
  return model;
}

}  // namespace

TEST_CASE("constraint residuals are the Plücker residual and the point difference", "[constraints]") {
  std::mt19937 rng(41);
  const Mechanism model = constrained_tree(rng);
  ChainData data = make_chain_data(model);
  State s;
  s.T_world_base = test::random_pose(rng, 2.0, 0.5);
  s.theta = VecX::Random(13);
  forward_kinematics(model, s, data);
  VecX r(constraint_rows(model));
  constraint_residual(model, data, r);
  double worst = 0.0;
  for (std::size_t i = 0; i < model.constraints.size(); ++i) {
    const Constraint& c = model.constraints[i];
    const Vec3 p_a = data.T_world_link[c.link_a] * c.p_a;
    if (c.type == ConstraintType::kPointOnLine) {
      // Distance from the line via its closest point, computed in link_b's frame.
      const Vec3 p_in_b = data.T_world_link[c.link_b].inverse() * p_a;
      const double dist = (p_in_b - closest_point(c.line_b, p_in_b)).norm();
      CHECK(std::abs(r.segment<3>(3 * i).norm() - dist) < 1e-14);
      worst = std::max(worst, dist);
    } else {
      const Vec3 p_b = data.T_world_link[c.link_b] * c.p_b;
      CHECK((r.segment<3>(3 * i) - (p_a - p_b)).norm() < 1e-15);
      worst = std::max(worst, (p_a - p_b).norm());
    }
  }
  CHECK(std::abs(constraint_deviation(model, data) - worst) < 1e-14);
  CHECK(worst > 0.0);
}

TEST_CASE("constraint Jacobian matches central finite differences", "[constraints]") {
  std::mt19937 rng(42);
  const Mechanism model = constrained_tree(rng);
  const int n = model.num_joints();
  const int rows = constraint_rows(model);
  ChainData data = make_chain_data(model);
  ChainData data_fd = make_chain_data(model);
  for (int trial = 0; trial < 3; ++trial) {
    State s;
    s.T_world_base = test::random_pose(rng, 2.0, 0.5);
    s.theta = VecX::Random(n) * 2.0;
    forward_kinematics(model, s, data);
    MatX J(rows, 6 + n);
    constraint_jacobian(model, data, J);
    MatX J_fd(rows, 6 + n);
    VecX r_plus(rows), r_minus(rows);
    const double h = 1e-6;
    for (int c = 0; c < 6 + n; ++c) {
      VecX delta = VecX::Zero(6 + n);
      delta[c] = h;
      forward_kinematics(model, retract(s, delta), data_fd);
      constraint_residual(model, data_fd, r_plus);
      forward_kinematics(model, retract(s, -delta), data_fd);
      constraint_residual(model, data_fd, r_minus);
      J_fd.col(c) = (r_plus - r_minus) / (2 * h);
    }
    CHECK((J - J_fd).cwiseAbs().maxCoeff() < 1e-8);
    CHECK(J.cwiseAbs().maxCoeff() > 1e-2);
  }
}

TEST_CASE("base motion does not change satisfied constraints", "[constraints]") {
  // dr/dξ_base = ω × r for a point on a base line, so at r = 0 the base columns vanish.
  const Mechanism model = test::slider_crank();
  ChainData data = make_chain_data(model);
  State s;
  s.T_world_base = SE3::Identity();
  s.theta = VecX::Zero(3);
  forward_kinematics(model, s, data);
  MatX J(6, 9);
  constraint_jacobian(model, data, J);
  CHECK(J.leftCols<6>().cwiseAbs().maxCoeff() < 1e-15);
  CHECK(constraint_deviation(model, data) == 0.0);
}

TEST_CASE("constraint functions reject wrong output sizes", "[constraints][bad_input]") {
  const Mechanism model = test::slider_crank();
  ChainData data = make_chain_data(model);
  State s;
  s.theta = VecX::Zero(3);
  forward_kinematics(model, s, data);
  VecX r(5);
  CHECK_THROWS_BUG(constraint_residual(model, data, r));
  CHECK_THROWS_WITH(constraint_residual(model, data, r), Contains("r has 5 rows, expected 6"));
  MatX J(6, 8);
  CHECK_THROWS_WITH(constraint_jacobian(model, data, J), Contains("J is 6x8, expected 6x9"));
  const ChainData other = make_chain_data(test::three_joint_chain());
  const Mechanism scissor = test::scissor();
  CHECK_THROWS_WITH(constraint_deviation(scissor, other), Contains("ChainData has 4 links"));
}
