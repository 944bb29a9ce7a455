#include "core/dof.hpp"

#include <Eigen/SVD>
#include <catch2/catch.hpp>

#include "core/assembly.hpp"
#include "core/constraints.hpp"
#include "core/kinematics.hpp"
#include "tests/core/test_mechanisms.hpp"

using namespace lct;
using Catch::Matchers::Contains;

namespace {

State slider_crank_state(double phi) {
  State s;
  s.theta = test::slider_crank_closed_form({}, phi);
  return s;
}

int rank_of(const MatX& A) {
  const Eigen::JacobiSVD<MatX> svd(A);
  const VecX sv = svd.singularValues();
  int rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv[i] > 1e-9 * sv[0] ? 1 : 0;
  return rank;
}

}  // namespace

TEST_CASE("Grübler count of the slider-crank, with its arithmetic", "[dof]") {
  const GrueblerCount g = gruebler_count(test::slider_crank());
  CHECK(g.moving_links == 3);
  CHECK(g.joints == 5);  // 3 revolute joints + 2 point-on-line constraints
  // Spatial: 6·3 − (3·5 + 2·2) = −1; the planar mechanism's constraints are not
  // independent in space, which is why the count is wrong and the rank is the truth.
  CHECK(g.spatial == -1);
  CHECK(g.spatial_arithmetic() == "F = 6*3 - (5 + 5 + 5 + 2 + 2) = 18 - 19 = -1");
  CHECK(g.planar == 1);
  CHECK(g.planar_arithmetic() == "F = 3*3 - (2 + 2 + 2 + 1 + 1) = 9 - 8 = 1");
  REQUIRE(g.terms.size() == 5);
  CHECK(g.terms[3].kind == "point-on-line");
  CHECK(g.terms[3].f_spatial == 4);
}

TEST_CASE("Grübler count of the scissor counts point-on-point constraints with f = 3", "[dof]") {
  const GrueblerCount g = gruebler_count(test::scissor());
  CHECK(g.moving_links == 4);
  CHECK(g.spatial == 6 * 4 - (4 * 5 + 3 + 2));
  CHECK(g.planar == 1);
  CHECK(g.planar_arithmetic() == "F = 3*4 - (2 + 2 + 2 + 2 + 2 + 1) = 12 - 11 = 1");
}

TEST_CASE("numeric DOF of the slider-crank is 1 at regular configurations", "[dof]") {
  const Mechanism model = test::slider_crank();
  for (double deg : {20.0, 75.0, 140.0, 250.0}) {
    const NumericDof d = numeric_dof(model, slider_crank_state(deg * M_PI / 180.0));
    INFO("phi = " << deg << " deg, singular values " << d.singular_values.transpose());
    CHECK(d.joints == 3);
    CHECK(d.rank == 2);
    CHECK(d.dof == 1);
    CHECK(d.tolerance == Approx(1e-9 * d.singular_values[0]));
    CHECK(d.singular_values[1] > 1e-3);
  }
}

TEST_CASE("numeric DOF of the scissor is 1 and of an unconstrained chain is its joints", "[dof]") {
  State s;
  s.theta = test::scissor_closed_form({}, 30.0 * M_PI / 180.0);
  const NumericDof d = numeric_dof(test::scissor(), s);
  CHECK(d.rank == 3);
  CHECK(d.dof == 1);
  State c;
  c.theta = VecX::Zero(3);
  const NumericDof free_chain = numeric_dof(test::three_joint_chain(), c);
  CHECK(free_chain.rank == 0);
  CHECK(free_chain.dof == 3);
}

TEST_CASE("paper section 3: one rod point seen in stereo fixes all three joints only with the "
          "constraints", "[dof][paper]") {
  const Mechanism model = test::slider_crank();
  ChainData data = make_chain_data(model);
  const Vec3 p_rod(0.004, 0.05, 0.01);  // a point on the connecting rod, rod frame
  const Vec3 centres[2] = {Vec3(-0.25, 0.08, 0.6), Vec3(0.25, 0.08, 0.6)};
  // Away from the dead centres (0°, 180°), where the observation degenerates.
  for (double deg : {30.0, 60.0, 100.0, 135.0, 225.0, 300.0}) {
    forward_kinematics(model, slider_crank_state(deg * M_PI / 180.0), data);
    const Vec3 p_world = data.T_world_link[2] * p_rod;
    MatX J_point(3, 9);
    point_jacobian(model, data, 2, p_world, J_point);
    MatX rays(6, 3);  // base fixed: the joint columns only
    for (int cam = 0; cam < 2; ++cam) {
      const PluckerLine ray = PluckerLine::from_points(centres[cam], p_world);
      // d(p × n − m) = −n^ dp
      rays.middleRows<3>(3 * cam) = -hat(ray.n) * J_point.rightCols(3);
    }
    MatX C(6, 9);
    constraint_jacobian(model, data, C);
    MatX with_constraints(12, 3);
    with_constraints << rays, C.rightCols(3);
    INFO("phi = " << deg << " deg");
    CHECK(rank_of(rays) == 2);
    CHECK(rank_of(with_constraints) == 3);
  }
}

TEST_CASE("numeric_dof rejects a state of the wrong size", "[dof][bad_input]") {
  State s;
  s.theta = VecX::Zero(2);
  CHECK_THROWS_WITH(numeric_dof(test::slider_crank(), s), Contains("state.theta has 2 values"));
}
