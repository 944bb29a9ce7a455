// Extrapolation over the outer rounds (tracker/round_extrapolation.hpp):
// on a geometric creep toward a state it lands on that state, and it
// leaves every other sequence of steps alone.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/se3.hpp"
#include "tracker/round_extrapolation.hpp"

namespace lct {
namespace {

/// x_k = x* + ρ^k e: the joints linearly, the base as exp(ρ^k ξ) T*.
State creep(const State& target, const VecX& joint_error, const Twist& base_error, double scale) {
  State s;
  s.theta = target.theta + scale * joint_error;
  s.T_world_base = exp_se3(scale * base_error) * target.T_world_base;
  return s;
}

State target_state() {
  State s;
  s.theta = VecX(3);
  s.theta << 0.3, -1.1, 0.02;
  Twist xi;
  xi << 0.1, -0.2, 0.3, 0.5, 0.1, 1.2;
  s.T_world_base = exp_se3(xi);
  return s;
}

double pose_distance(const State& a, const State& b) {
  return log_se3(a.T_world_base * b.T_world_base.inverse()).norm() + (a.theta - b.theta).norm();
}

}  // namespace

TEST_CASE("round extrapolation: a geometric creep is moved on to its limit", "[tracker][extrapolation]") {
  const State target = target_state();
  VecX e(3);
  e << 0.02, -0.01, 0.004;
  Twist xi;
  xi << 0.003, 0.001, -0.002, 0.001, -0.002, 0.0005;
  const double rho = GENERATE(0.3, 0.6, 0.75);
  const double motion0 = 1.0;  // image motion ∝ the step's size
  const State x0 = creep(target, e, xi, 1.0), x1 = creep(target, e, xi, rho);
  State x2 = creep(target, e, xi, rho * rho);
  VecX last_step, step;
  // The first solve has no step before it: nothing moves.
  State first = x1;
  CHECK_FALSE(extrapolate_rounds(x0, motion0 * (1 - rho), 0.0, VecX(), 0.8, &last_step, &first));
  CHECK(pose_distance(first, x1) < 1e-12);
  REQUIRE(last_step.size() == 9);
  CHECK(last_step.head(3).isApprox((rho - 1.0) * e, 1e-12));
  CHECK(last_step.tail<6>().isApprox((rho - 1.0) * xi, 1e-9));
  // The second is ρ times the first: the sum of the rest lands on the target.
  CHECK(extrapolate_rounds(x1, motion0 * rho * (1 - rho), motion0 * (1 - rho), last_step, 0.8, &step, &x2));
  CHECK(pose_distance(x2, target) < 1e-9);
  CHECK(pose_distance(x1, target) > 1e-3);
}

TEST_CASE("round extrapolation: a base the solves left alone stays bit for bit", "[tracker][extrapolation]") {
  const State target = target_state();
  VecX e(3);
  e << 0.02, -0.01, 0.004;
  const double rho = 0.6;
  // fix_base: every state of the rounds has the start's base.
  const State x0 = creep(target, e, Twist::Zero(), 1.0), x1 = creep(target, e, Twist::Zero(), rho);
  State x2 = creep(target, e, Twist::Zero(), rho * rho);
  VecX last_step, step;
  State first = x1;
  extrapolate_rounds(x0, 1.0 - rho, 0.0, VecX(), 0.8, &last_step, &first);
  CHECK(last_step.tail<6>().isZero(0.0));
  REQUIRE(extrapolate_rounds(x1, rho * (1.0 - rho), 1.0 - rho, last_step, 0.8, &step, &x2));
  CHECK(step.tail<6>().isZero(0.0));
  CHECK(x2.T_world_base.matrix() == target.T_world_base.matrix());
  CHECK((x2.theta - target.theta).norm() < 1e-12);
}

TEST_CASE("round extrapolation: no move on a drift, a turn or a near convergence", "[tracker][extrapolation]") {
  const State target = target_state();
  VecX e(3);
  e << 0.02, -0.01, 0.004;
  Twist xi = Twist::Zero();
  xi(3) = 0.002;
  const State x0 = creep(target, e, xi, 1.0), x1 = creep(target, e, xi, 0.6);
  VecX last_step, step;
  State s = x1;
  extrapolate_rounds(x0, 0.4, 0.0, VecX(), 0.8, &last_step, &s);
  SECTION("a ratio at or above the limit: a drift") {
    State x2 = creep(target, e, xi, 0.6 - 0.4 * 0.85);
    const State before = x2;
    CHECK_FALSE(extrapolate_rounds(x1, 0.4 * 0.85, 0.4, last_step, 0.8, &step, &x2));
    CHECK(pose_distance(x2, before) < 1e-12);
    // A motion ratio of 1.02, as the 4-stage pantograph's growing steps (the
    // ratio is what the function is given; x2's step itself is unchanged).
    CHECK_FALSE(extrapolate_rounds(x1, 0.4 * 1.02, 0.4, last_step, 0.8, &step, &x2));
    CHECK(pose_distance(x2, before) < 1e-12);
  }
  SECTION("a step that turned away from the last") {
    // At right angles to the last step: the joints along (e1, −e0, 0), the base still.
    State x2 = x1;
    x2.theta(0) += 0.24 * e(1);
    x2.theta(1) -= 0.24 * e(0);
    const State before = x2;
    CHECK_FALSE(extrapolate_rounds(x1, 0.4 * 0.6, 0.4, last_step, 0.8, &step, &x2));
    CHECK(step.dot(last_step) / (step.norm() * last_step.norm()) < round_extrapolation::kMinCosine);
    CHECK(pose_distance(x2, before) < 1e-12);
  }
  SECTION("a step much smaller than the last: nearly converged") {
    State x2 = creep(target, e, xi, 0.6 - 0.4 * 0.1);
    const State before = x2;
    CHECK_FALSE(extrapolate_rounds(x1, 0.4 * 0.1, 0.4, last_step, 0.8, &step, &x2));
    CHECK(pose_distance(x2, before) < 1e-12);
  }
  SECTION("the option at 0 turns it off") {
    State x2 = creep(target, e, xi, 0.36);
    const State before = x2;
    CHECK_FALSE(extrapolate_rounds(x1, 0.4 * 0.6, 0.4, last_step, 0.0, &step, &x2));
    CHECK(pose_distance(x2, before) < 1e-12);
    // With the ratio on, the same steps are extrapolated.
    CHECK(extrapolate_rounds(x1, 0.4 * 0.6, 0.4, last_step, 0.8, &step, &x2));
    CHECK(pose_distance(x2, target) < 1e-9);
  }
}

}  // namespace lct
