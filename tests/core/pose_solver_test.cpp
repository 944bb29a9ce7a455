#include "core/pose_solver.hpp"

#include <catch2/catch.hpp>
#include <random>

#include "core/constraints.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "tests/core/test_mechanisms.hpp"

using namespace lct;
using Catch::Matchers::Contains;

namespace {

constexpr double kDeg = M_PI / 180.0;

/// Rays from two cameras through every model point at the true state; each
/// observed point is displaced by Gaussian noise of sigma_m (m) first.
std::vector<Correspondence> stereo_correspondences(const Mechanism& model, const State& truth,
                                                   const std::vector<int>& links, int per_link,
                                                   double sigma_m, std::mt19937& rng) {
  ChainData data = make_chain_data(model);
  forward_kinematics(model, truth, data);
  const Vec3 centres[2] = {Vec3(-0.25, 0.08, 0.6), Vec3(0.25, 0.08, 0.6)};
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::vector<Correspondence> out;
  for (int link : links) {
    for (int i = 0; i < per_link; ++i) {
      Correspondence c;
      c.link = link;
      c.p_link = test::random_vec3(rng, 0.02);
      const Vec3 p = data.T_world_link[link] * c.p_link;
      const Vec3 observed = p + Vec3(noise(rng), noise(rng), noise(rng));
      c.ray_world = PluckerLine::from_points(centres[i % 2], observed);
      out.push_back(c);
    }
  }
  return out;
}

State slider_crank_truth(double phi) {
  State s;
  s.theta = test::slider_crank_closed_form({}, phi);
  return s;
}

double base_error(const State& a, const State& b) {
  return log_se3(a.T_world_base.inverse() * b.T_world_base).cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("solver recovers a random pose of a 3-joint chain from noiseless correspondences",
          "[pose_solver]") {
  std::mt19937 rng(51);
  const Mechanism model = test::three_joint_chain();
  PoseSolver solver(model);
  for (int trial = 0; trial < 5; ++trial) {
    State truth;
    truth.T_world_base = test::random_pose(rng, M_PI, 0.5);
    truth.theta = VecX::Random(3);
    ChainData data = make_chain_data(model);
    forward_kinematics(model, truth, data);
    std::vector<Correspondence> corrs;
    for (int link = 0; link < 4; ++link) {
      for (int i = 0; i < 8; ++i) {
        Correspondence c;
        c.link = link;
        c.p_link = test::random_vec3(rng, 0.05);
        // Any line through the true point is a valid observation of it.
        c.ray_world = PluckerLine::from_point_direction(data.T_world_link[link] * c.p_link,
                                                        test::random_unit(rng));
        corrs.push_back(c);
      }
    }
    // Start 20° and 5 cm away: the base turned 20° about a random axis and
    // shifted 5 cm, every joint 20° off.
    State start = truth;
    Twist off;
    off.head<3>() = test::random_unit(rng) * 20.0 * kDeg;
    off.tail<3>() = test::random_unit(rng) * 0.05;
    start.T_world_base = exp_se3(off) * truth.T_world_base;
    start.theta.array() += 20.0 * kDeg;
    const SolverSummary summary = solver.solve({}, corrs, start);
    INFO(summary.brief_report());
    CHECK(summary.converged);
    CHECK(summary.iterations <= 20);
    CHECK(summary.final_cost < 1e-24);
    CHECK(summary.initial_cost > 1e-4);
    CHECK((start.theta - truth.theta).cwiseAbs().maxCoeff() < 1e-9);
    CHECK(base_error(start, truth) < 1e-9);
  }
}

TEST_CASE("soft (default weight) and hard solutions agree to < 0.01 degrees on noisy data",
          "[pose_solver]") {
  std::mt19937 rng(52);
  const Mechanism model = test::slider_crank();
  for (bool fix_base : {true, false}) {
    for (double deg : {50.0, 130.0, 250.0}) {
      const State truth = slider_crank_truth(deg * kDeg);
      const auto corrs = stereo_correspondences(model, truth, {0, 1, 2, 3}, 30, 0.001, rng);
      State start = truth;
      start.theta.array() += 3.0 * kDeg;
      SolverOptions soft;
      soft.fix_base = fix_base;
      SolverOptions hard = soft;
      hard.constraint_mode = ConstraintMode::kHard;
      State s_soft = start, s_hard = start;
      const SolverSummary sum_soft = solve_pose(soft, model, corrs, s_soft);
      const SolverSummary sum_hard = solve_pose(hard, model, corrs, s_hard);
      INFO("fix_base " << fix_base << ", phi " << deg << "\n soft: " << sum_soft.brief_report()
                       << "\n hard: " << sum_hard.brief_report());
      CHECK(sum_soft.converged);
      CHECK(sum_hard.converged);
      CHECK(sum_hard.constraint_deviation_m <= 1e-12);
      CHECK(sum_soft.constraint_deviation_m < 1e-5);
      const double diff_deg = (s_soft.theta - s_hard.theta).cwiseAbs().maxCoeff() / kDeg;
      CHECK(diff_deg < 0.01);
      // The noise is real: the solution is not the truth, only close to it.
      CHECK((s_hard.theta - truth.theta).cwiseAbs().maxCoeff() / kDeg < 1.0);
      if (fix_base) {
        CHECK(s_soft.T_world_base.matrix() == truth.T_world_base.matrix());
      }
    }
  }
}

TEST_CASE("the soft constraint violation falls as 1/w^2", "[pose_solver]") {
  // Recorded (seed 53, 1 mm noise, 120 correspondences, base fixed, φ = 70°;
  // README figure): w = 10 → 8.2e-7 m, w = 100 (the default) → 8.3e-9 m,
  // w = 1000 → 8.3e-11 m. Soft vs hard at w = 100 (test above): < 2e-5°.
  std::mt19937 rng(53);
  const Mechanism model = test::slider_crank();
  const State truth = slider_crank_truth(70.0 * kDeg);
  const auto corrs = stereo_correspondences(model, truth, {1, 2, 3}, 40, 0.001, rng);
  double deviation[3];
  const double weights[3] = {10.0, 100.0, 1000.0};
  for (int i = 0; i < 3; ++i) {
    SolverOptions o;
    o.fix_base = true;
    o.constraint_weight = weights[i];
    State s = truth;
    const SolverSummary summary = solve_pose(o, model, corrs, s);
    REQUIRE(summary.converged);
    deviation[i] = summary.constraint_deviation_m;
    INFO("w = " << weights[i] << ": deviation " << deviation[i] << " m");
    CHECK(deviation[i] > 0.0);
  }
  INFO("deviations " << deviation[0] << ", " << deviation[1] << ", " << deviation[2] << " m");
  const double ratio_low = deviation[0] / deviation[1];
  const double ratio_high = deviation[1] / deviation[2];
  CHECK(ratio_low >= 50.0);
  CHECK(ratio_low <= 200.0);
  CHECK(ratio_high >= 50.0);
  CHECK(ratio_high <= 200.0);
  // With the default weight the violation is far below the noise (1 mm).
  CHECK(deviation[1] < 1e-6);
  // Off mode ignores the constraints and violates them at the noise level.
  SolverOptions off;
  off.fix_base = true;
  off.constraint_mode = ConstraintMode::kOff;
  State s_off = truth;
  const SolverSummary sum_off = solve_pose(off, model, corrs, s_off);
  CHECK(sum_off.constraint_deviation_m > 100.0 * deviation[1]);
}

TEST_CASE("a robust loss rejects outlier correspondences", "[pose_solver]") {
  std::mt19937 rng(54);
  const Mechanism model = test::slider_crank();
  const State truth = slider_crank_truth(40.0 * kDeg);
  auto corrs = stereo_correspondences(model, truth, {1, 2, 3}, 40, 0.0005, rng);
  // 10% gross outliers: rays moved 5 cm sideways.
  for (std::size_t i = 0; i < corrs.size(); i += 10) {
    const Vec3 p = closest_point(corrs[i].ray_world, Vec3::Zero()) + Vec3(0.05, -0.03, 0.0);
    corrs[i].ray_world = PluckerLine::from_point_direction(p, corrs[i].ray_world.n);
  }
  SolverOptions plain;
  plain.fix_base = true;
  SolverOptions tukey = plain;
  tukey.robust_loss = RobustLoss::kTukey;
  tukey.robust_scale_m = 0.005;
  SolverOptions huber = plain;
  huber.robust_loss = RobustLoss::kHuber;
  huber.robust_scale_m = 0.002;
  State s_plain = truth, s_tukey = truth, s_huber = truth;
  solve_pose(plain, model, corrs, s_plain);
  const SolverSummary sum_tukey = solve_pose(tukey, model, corrs, s_tukey);
  const SolverSummary sum_huber = solve_pose(huber, model, corrs, s_huber);
  const double err_plain = (s_plain.theta - truth.theta).cwiseAbs().maxCoeff() / kDeg;
  const double err_tukey = (s_tukey.theta - truth.theta).cwiseAbs().maxCoeff() / kDeg;
  const double err_huber = (s_huber.theta - truth.theta).cwiseAbs().maxCoeff() / kDeg;
  INFO("errors (deg): plain " << err_plain << ", huber " << err_huber << ", tukey " << err_tukey
                              << "\n" << sum_tukey.brief_report());
  CHECK(sum_tukey.converged);
  CHECK(sum_huber.converged);
  CHECK(err_tukey < 0.2 * err_plain);
  CHECK(err_huber < err_plain);
}

TEST_CASE("zero correspondences: constraints only, or nothing to solve", "[pose_solver]") {
  const Mechanism model = test::slider_crank();
  State s = slider_crank_truth(60.0 * kDeg);
  s.theta[1] += 0.1;  // off the constraints
  SolverOptions o;
  o.fix_base = true;
  const SolverSummary summary = solve_pose(o, model, {}, s);
  CHECK(summary.termination_type == TerminationType::kConstraintsOnly);
  CHECK(summary.converged);
  CHECK(summary.usable);
  CHECK(summary.constraint_deviation_m <= 1e-12);
  CHECK_THAT(summary.termination, Contains("no correspondences"));

  const Mechanism chain = test::three_joint_chain();
  State c;
  c.theta = VecX::Constant(3, 0.3);
  const State before = c;
  const SolverSummary none = solve_pose({}, chain, {}, c);
  CHECK(none.termination_type == TerminationType::kNothingToSolve);
  CHECK_FALSE(none.usable);
  CHECK(c.theta == before.theta);
  CHECK_THAT(none.brief_report(), Contains("nothing_to_solve"));
}

TEST_CASE("SolverOptions::is_valid names the bad field", "[pose_solver][bad_input]") {
  std::string why;
  CHECK(SolverOptions{}.is_valid(&why));
  SolverOptions o;
  o.constraint_weight = 0.0;
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Contains("SolverOptions.constraint_weight") && Contains("> 0"));
  o = {};
  o.max_iterations = 0;
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Contains("max_iterations"));
  o = {};
  o.robust_scale_m = NAN;
  CHECK_FALSE(o.is_valid(nullptr));
}

TEST_CASE("solve_pose: a bad correspondence is a programming error, a non-finite one a non-usable solve",
          "[pose_solver][bad_input]") {
  const Mechanism model = test::slider_crank();
  std::mt19937 rng(55);
  const State truth = slider_crank_truth(0.5);
  auto corrs = stereo_correspondences(model, truth, {1, 2}, 3, 0.0, rng);
  State s = truth;
  const auto non_finite = [&](const std::vector<Correspondence>& bad, const char* named) {
    State start = truth;
    start.theta[0] += 0.01;
    const State before = start;
    const SolverSummary summary = solve_pose({}, model, bad, start);
    INFO(summary.brief_report());
    CHECK(summary.termination_type == TerminationType::kNonFinite);
    CHECK_FALSE(summary.usable);
    CHECK_THAT(summary.termination, Contains(named) && Contains("non-finite"));
    CHECK(start.theta == before.theta);  // the start state is returned
  };

  auto bad = corrs;
  bad[2].p_link.x() = NAN;
  non_finite(bad, "correspondences[2].p_link");
  bad = corrs;
  bad[4].ray_world.m.z() = INFINITY;
  non_finite(bad, "correspondences[4].ray_world");
  bad = corrs;
  bad[1].link = 9;
  CHECK_THROWS_AS(solve_pose({}, model, bad, s), std::logic_error);
  CHECK_THROWS_WITH(solve_pose({}, model, bad, s), Contains("correspondences[1].link = 9"));
  bad = corrs;
  bad[0].ray_world.n *= 2.0;
  CHECK_THROWS_WITH(solve_pose({}, model, bad, s), Contains("correspondences[0].ray_world.n") &&
                                                       Contains("unit direction"));
  bad = corrs;
  bad[3].weight = -1.0;
  CHECK_THROWS_WITH(solve_pose({}, model, bad, s), Contains("correspondences[3].weight"));

  State wrong;
  wrong.theta = VecX::Zero(4);
  CHECK_THROWS_AS(solve_pose({}, model, corrs, wrong), std::logic_error);
  CHECK_THROWS_WITH(solve_pose({}, model, corrs, wrong), Contains("state.theta has 4 values"));
  State nan_state = truth;
  nan_state.theta[0] = NAN;
  const SolverSummary nan_summary = solve_pose({}, model, corrs, nan_state);
  CHECK(nan_summary.termination_type == TerminationType::kNonFinite);
  CHECK_FALSE(nan_summary.usable);
  CHECK_THAT(nan_summary.termination, Contains("non-finite"));
  SolverOptions o;
  o.constraint_weight = -3.0;
  CHECK_THROWS_AS(solve_pose(o, model, corrs, s), InputError);
  CHECK_THROWS_WITH(solve_pose(o, model, corrs, s), Contains("constraint_weight"));
  Mechanism broken = model;
  broken.links[3].parent = 3;
  CHECK_THROWS_WITH(PoseSolver(broken), Contains("links[3] 'piston'.parent"));
}

namespace {

/// A residual block written only against the public interface: the 3 rows
/// √weight · (p × n − m) of one known link point on one world ray, with the
/// Jacobian J = dr/dδξ = −n^ [−p^ I] = [n^ p^, −n^].
class KnownPointBlock final : public ResidualBlock {
 public:
  KnownPointBlock(int link, const Vec3& p_link, const PluckerLine& ray, double weight)
      : link_(link), p_link_(p_link), ray_(ray), sqrt_w_(std::sqrt(weight)) {}
  int num_rows() const override { return 3; }
  double evaluate(const ChainData& data, bool) override {
    return (sqrt_w_ * residual(ray_, data.T_world_link[link_] * p_link_)).squaredNorm();
  }
  void linearize(const ChainData& data, LinkSystem& system) override {
    const Vec3 p = data.T_world_link[link_] * p_link_;
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = hat(ray_.n) * hat(p);
    J.rightCols<3>() = -hat(ray_.n);
    const Vec3 r = residual(ray_, p);
    system.add_rows<3>(link_, sqrt_w_ * J, Vec3(sqrt_w_ * r));
  }

 private:
  int link_;
  Vec3 p_link_;
  PluckerLine ray_;
  double sqrt_w_;
};

}  // namespace

TEST_CASE("a residual block's rows enter the solve exactly as point-on-ray rows do", "[pose_solver][modality]") {
  const Mechanism model = test::slider_crank();
  std::mt19937 rng(91);
  const State truth = slider_crank_truth(35.0 * kDeg);
  const std::vector<Correspondence> corrs = stereo_correspondences(model, truth, {1, 2, 3}, 12, 5e-4, rng);
  SolverOptions o;
  o.fix_base = true;
  State start = truth;
  start.theta[0] += 4.0 * kDeg;

  // The same rows, once as the solver's point-on-ray rows, once as blocks of
  // weight 1/N each (the point-on-ray rows are scaled by 1/N).
  State a = start;
  const SolverSummary sa = solve_pose(o, model, corrs, a);
  std::vector<std::unique_ptr<KnownPointBlock>> owned;
  std::vector<ResidualBlock*> blocks;
  for (const Correspondence& c : corrs) {
    owned.push_back(std::make_unique<KnownPointBlock>(c.link, c.p_link, c.ray_world, 1.0 / corrs.size()));
    blocks.push_back(owned.back().get());
  }
  State b = start;
  PoseSolver solver(model);
  const SolverSummary sb = solver.solve(o, blocks, b);
  INFO(sa.brief_report() << "\n" << sb.brief_report());
  REQUIRE(sa.usable);
  REQUIRE(sb.usable);
  CHECK(sb.num_residual_rows == 3 * static_cast<int>(corrs.size()));
  CHECK((a.theta - b.theta).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(sb.final_cost == Approx(sa.final_cost).epsilon(1e-6));
}

TEST_CASE("a heavily weighted block lands its point on its ray, the block's normal equations match finite differences",
          "[pose_solver][modality]") {
  const Mechanism model = test::slider_crank();
  std::mt19937 rng(17);
  const State truth = slider_crank_truth(80.0 * kDeg);
  const std::vector<Correspondence> corrs = stereo_correspondences(model, truth, {1, 2, 3}, 10, 1e-3, rng);
  // One known point of the crank, observed where it is with the crank 2°
  // further on: the block must win over the correspondences of the truth.
  ChainData data = make_chain_data(model);
  forward_kinematics(model, slider_crank_truth(82.0 * kDeg), data);
  const Vec3 p_link(0.01, 0.004, 0.0);
  const Vec3 eye(0.1, -0.3, 0.5);
  const PluckerLine ray = PluckerLine::from_points(eye, data.T_world_link[1] * p_link);
  KnownPointBlock known(1, p_link, ray, 1e8);
  std::vector<Correspondence> rows = corrs;
  PointOnRayBlock point_on_ray;
  point_on_ray.set(model, &rows, RobustLoss::kNone, 0.005);
  std::vector<ResidualBlock*> blocks{&point_on_ray, &known};

  SolverOptions o;
  o.fix_base = true;
  o.max_iterations = 100;
  State s = truth;
  PoseSolver solver(model);
  const SolverSummary summary = solver.solve(o, blocks, s);
  INFO(summary.brief_report());
  REQUIRE(summary.usable);
  forward_kinematics(model, s, data);
  CHECK(residual(ray, data.T_world_link[1] * p_link).norm() < 1e-9);
  CHECK(std::abs(s.theta[0] - 82.0 * kDeg) < 1e-4);

  // g = Jᵀr of the block's rows against central differences of its cost
  // |r|² (d cost / dδξ = 2 g) under the left perturbation exp(δξ) T_world_link.
  LinkSystem system;
  system.reset(model.num_links());
  forward_kinematics(model, truth, data);
  known.evaluate(data, true);
  known.linearize(data, system);
  const Vec6 g = system.link(1).g;
  const double h = 1e-7;
  for (int i = 0; i < 6; ++i) {
    ChainData moved = data;
    Vec6 xi = Vec6::Zero();
    xi[i] = h;
    moved.T_world_link[1] = exp_se3(xi) * data.T_world_link[1];
    const double cp = known.evaluate(moved, false);
    xi[i] = -h;
    moved.T_world_link[1] = exp_se3(xi) * data.T_world_link[1];
    const double cm = known.evaluate(moved, false);
    CHECK((cp - cm) / (2 * h) == Approx(2.0 * g[i]).margin(1e-3 * (1.0 + std::abs(2.0 * g[i]))));
  }
  CHECK(system.link(1).used);
  CHECK_FALSE(system.link(2).used);
  CHECK((system.link(1).H - system.link(1).H.transpose()).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("rows that leave joints undetermined are rank-deficient: those joints are held, the rest solved",
          "[pose_solver]") {
  const Mechanism chain = test::three_joint_chain();
  std::mt19937 rng(5);
  State truth;
  truth.theta = VecX::Constant(3, 0.2);
  // Points of link 1 only: joints 2 and 3 (links 2, 3) are seen by no row and
  // the chain has no constraint rows.
  const std::vector<Correspondence> corrs = stereo_correspondences(chain, truth, {1}, 12, 0.0, rng);
  SolverOptions o;
  o.fix_base = true;
  o.max_iterations = 100;
  State s = truth;
  s.theta[0] += 0.05;
  s.theta[1] -= 0.03;
  s.theta[2] += 0.07;
  const State before = s;
  const SolverSummary summary = solve_pose(o, chain, corrs, s);
  INFO(summary.brief_report());
  CHECK(summary.termination_type == TerminationType::kRankDeficient);
  CHECK(std::string(termination_name(summary.termination_type)) == "rank_deficient");
  CHECK(summary.usable);
  CHECK(summary.converged);
  CHECK(std::abs(s.theta[0] - truth.theta[0]) < 1e-8);        // determined by link 1's rows
  CHECK(std::abs(s.theta[1] - before.theta[1]) < 1e-9);       // held
  CHECK(std::abs(s.theta[2] - before.theta[2]) < 1e-9);

  // Every link observed: determined.
  const std::vector<Correspondence> all = stereo_correspondences(chain, truth, {1, 2, 3}, 12, 0.0, rng);
  State t = before;
  const SolverSummary ok = solve_pose(o, chain, all, t);
  INFO(ok.brief_report());
  CHECK(ok.termination_type == TerminationType::kConverged);
  CHECK(ok.usable);
  CHECK((t.theta - truth.theta).cwiseAbs().maxCoeff() < 1e-8);
}
