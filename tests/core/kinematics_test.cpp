#include "core/kinematics.hpp"

#include <catch2/catch.hpp>

#include "tests/throws_bug.hpp"
#include <random>
#include <vector>

#include "core/error.hpp"
#include "tests/core/test_mechanisms.hpp"

using namespace lct;
using Catch::Matchers::Contains;

namespace {

State random_state(std::mt19937& rng, int n_joints) {
  State s;
  s.T_world_base = test::random_pose(rng, 3.0, 1.0);
  s.theta = VecX::Zero(n_joints);
  for (int j = 0; j < n_joints; ++j) {
    s.theta[j] = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
  }
  return s;
}

/// Eq. 4 written out: walk from link k to the root, then multiply root first.
SE3 pose_by_product(const Mechanism& model, const State& s, int k) {
  std::vector<int> path;
  for (int i = k; i > 0; i = model.links[i].parent) path.insert(path.begin(), i - 1);
  SE3 T = s.T_world_base;
  for (int j : path) T = T * exp_se3(s.theta[j] * model.joints[j].xi);
  return T * model.links[k].T_base_link_zero;
}

}  // namespace

TEST_CASE("forward kinematics is the product of exponentials root to link (eq. 4)", "[kinematics]") {
  std::mt19937 rng(21);
  const Mechanism model = test::random_tree(rng, 13);
  ChainData data = make_chain_data(model);
  for (int trial = 0; trial < 5; ++trial) {
    const State s = random_state(rng, 13);
    forward_kinematics(model, s, data);
    for (int k = 0; k < model.num_links(); ++k) {
      const SE3 expected = pose_by_product(model, s, k);
      CHECK((data.T_world_link[k].matrix() - expected.matrix()).cwiseAbs().maxCoeff() < 1e-13);
      CHECK((s.T_world_base * data.T_base_link[k]).matrix().isApprox(expected.matrix(), 1e-12));
    }
  }
  // At θ = 0 and identity base, every link is at its zero pose.
  State zero;
  zero.theta = VecX::Zero(13);
  forward_kinematics(model, zero, data);
  for (int k = 0; k < model.num_links(); ++k) {
    CHECK((data.T_world_link[k].matrix() - model.links[k].T_base_link_zero.matrix())
              .cwiseAbs()
              .maxCoeff() < 1e-15);
  }
}

TEST_CASE("point Jacobians match central finite differences through retract (13-joint tree)",
          "[kinematics]") {
  std::mt19937 rng(22);
  const Mechanism model = test::random_tree(rng, 13);
  const int n = model.num_joints();
  ChainData data = make_chain_data(model);
  ChainData data_fd = make_chain_data(model);
  int prismatic_columns_checked = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const State s = random_state(rng, n);
    forward_kinematics(model, s, data);
    for (int k = 0; k < model.num_links(); ++k) {
      const Vec3 p_link = test::random_vec3(rng, 0.2);
      const Vec3 p_world = data.T_world_link[k] * p_link;
      MatX J(3, 6 + n);
      point_jacobian(model, data, k, p_world, J);
      MatX J_fd(3, 6 + n);
      const double h = 1e-6;
      for (int c = 0; c < 6 + n; ++c) {
        VecX delta = VecX::Zero(6 + n);
        delta[c] = h;
        forward_kinematics(model, retract(s, delta), data_fd);
        const Vec3 plus = data_fd.T_world_link[k] * p_link;
        forward_kinematics(model, retract(s, -delta), data_fd);
        const Vec3 minus = data_fd.T_world_link[k] * p_link;
        J_fd.col(c) = (plus - minus) / (2 * h);
      }
      INFO("link " << k);
      CHECK((J - J_fd).cwiseAbs().maxCoeff() < 1e-8);
      for (int j = 0; j < n; ++j) {
        if (!data.moves(k, j)) {
          CHECK(J.col(6 + j).isZero(0.0));
        } else if (model.joints[j].type == JointType::kPrismatic) {
          ++prismatic_columns_checked;
        }
      }
    }
  }
  CHECK(prismatic_columns_checked > 0);
}

TEST_CASE("ChainData ancestor lists follow the parents", "[kinematics]") {
  std::mt19937 rng(23);
  const Mechanism model = test::random_tree(rng, 13);
  const ChainData data = make_chain_data(model);
  CHECK(data.path_joints[0].empty());
  for (int k = 1; k < model.num_links(); ++k) {
    REQUIRE(!data.path_joints[k].empty());
    CHECK(data.path_joints[k].back() == k - 1);
    int count = 0;
    for (int i = k; i > 0; i = model.links[i].parent) ++count;
    CHECK(static_cast<int>(data.path_joints[k].size()) == count);
  }
}

TEST_CASE("retract applies the base twist on the left and adds joint values", "[kinematics]") {
  std::mt19937 rng(24);
  const State s = random_state(rng, 3);
  VecX delta(9);
  delta << 0.1, -0.2, 0.3, 0.01, 0.02, 0.03, 0.5, -0.5, 1.0;
  const State r = retract(s, delta);
  // Left multiplication, then the projection onto SE(3) (nearest_rigid),
  // which changes a rigid product only by rounding.
  CHECK((r.T_world_base.matrix() - (exp_se3(delta.head<6>()) * s.T_world_base).matrix())
            .cwiseAbs()
            .maxCoeff() < 1e-15);
  CHECK((r.theta - s.theta - delta.tail(3)).norm() < 1e-15);
}

TEST_CASE("kinematics reject mismatched sizes and non-finite values", "[kinematics][bad_input]") {
  std::mt19937 rng(25);
  const Mechanism model = test::random_tree(rng, 4);
  ChainData data = make_chain_data(model);
  State s;
  s.theta = VecX::Zero(3);
  CHECK_THROWS_BUG(forward_kinematics(model, s, data));
  CHECK_THROWS_WITH(forward_kinematics(model, s, data),
                    Contains("state.theta has 3 values") && Contains("4 joints"));
  s.theta = VecX::Zero(4);
  s.theta[2] = NAN;
  CHECK_THROWS_WITH(forward_kinematics(model, s, data), Contains("non-finite"));
  s.theta[2] = 0.0;
  s.T_world_base.translation().x() = INFINITY;
  CHECK_THROWS_WITH(forward_kinematics(model, s, data), Contains("T_world_base"));
  s.T_world_base = SE3::Identity();
  forward_kinematics(model, s, data);
  MatX J_bad(3, 9);
  CHECK_THROWS_WITH(point_jacobian(model, data, 1, Vec3::Zero(), J_bad),
                    Contains("J is 3x9, expected 3x10"));
  MatX J(3, 10);
  CHECK_THROWS_WITH(point_jacobian(model, data, 5, Vec3::Zero(), J),
                    Contains("link index 5"));
  CHECK_THROWS_WITH(retract(s, VecX::Zero(4)), Contains("delta_chi has 4 values"));
  VecX nan_delta = VecX::Zero(10);
  nan_delta[7] = NAN;
  CHECK_THROWS_WITH(retract(s, nan_delta), Contains("non-finite"));
  const Mechanism other = test::random_tree(rng, 6);
  CHECK_THROWS_WITH(forward_kinematics(model, s, (data = make_chain_data(other))),
                    Contains("another mechanism"));
}
