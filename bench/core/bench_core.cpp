// Benchmarks of the core math. The mechanisms are the ones the unit tests
// build (tests/core/test_mechanisms.hpp), so the figures refer to tested code.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "core/kinematics.hpp"
#include "core/pose_solver.hpp"
#include "core/se3.hpp"
#include "tests/core/test_mechanisms.hpp"

namespace {

using namespace lct;

void BM_ExpSe3(benchmark::State& st) {
  std::mt19937 rng(1);
  std::vector<Twist> twists(64);
  for (Twist& xi : twists) {
    xi.head<3>() = test::random_vec3(rng, 2.0);
    xi.tail<3>() = test::random_vec3(rng, 0.5);
  }
  std::size_t i = 0;
  for (auto _ : st) {
    SE3 T = exp_se3(twists[i++ & 63]);
    benchmark::DoNotOptimize(T);
  }
}
BENCHMARK(BM_ExpSe3);

/// Forward kinematics of a random 13-joint tree plus the 3 × 19 Jacobian of one
/// point on every one of its 14 links.
void BM_FkAndPointJacobians13(benchmark::State& st) {
  std::mt19937 rng(2);
  const Mechanism model = test::random_tree(rng, 13);
  ChainData data = make_chain_data(model);
  State s;
  s.T_world_base = test::random_pose(rng, 2.0, 0.5);
  s.theta = VecX::Random(13);
  std::vector<Vec3> p_link(model.num_links());
  for (Vec3& p : p_link) p = test::random_vec3(rng, 0.1);
  std::vector<MatX> J(model.num_links(), MatX(3, 6 + 13));
  for (auto _ : st) {
    forward_kinematics(model, s, data);
    for (int k = 0; k < model.num_links(); ++k) {
      point_jacobian(model, data, k, data.T_world_link[k] * p_link[k], J[k]);
    }
    benchmark::DoNotOptimize(J.back().data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FkAndPointJacobians13);

/// A full soft-constraint solve of the slider-crank (base free: 9 unknowns,
/// 2 point-on-line constraints) from 2000 noisy stereo correspondences,
/// starting 2° per joint and 2° / 1 cm on the base away from the truth.
void BM_SolvePose2000(benchmark::State& st) {
  std::mt19937 rng(3);
  const Mechanism model = test::slider_crank();
  State truth;
  truth.theta = test::slider_crank_closed_form({}, 0.7);
  ChainData data = make_chain_data(model);
  forward_kinematics(model, truth, data);
  const Vec3 centres[2] = {Vec3(-0.25, 0.08, 0.6), Vec3(0.25, 0.08, 0.6)};
  std::normal_distribution<double> noise(0.0, 0.001);
  std::vector<Correspondence> corrs;
  for (int i = 0; i < 2000; ++i) {
    Correspondence c;
    c.link = 1 + i % 3;
    c.p_link = test::random_vec3(rng, 0.02);
    const Vec3 p = data.T_world_link[c.link] * c.p_link + Vec3(noise(rng), noise(rng), noise(rng));
    c.ray_world = PluckerLine::from_points(centres[i % 2], p);
    corrs.push_back(c);
  }
  State start = truth;
  start.theta.array() += 2.0 * 3.14159265358979 / 180.0;
  Twist off;
  off << 0.02, -0.02, 0.02, 0.01, 0.0, -0.005;
  start.T_world_base = exp_se3(off);
  PoseSolver solver(model);
  SolverOptions options;
  int iterations = 0;
  bool converged = true;
  for (auto _ : st) {
    State s = start;
    const SolverSummary summary = solver.solve(options, corrs, s);
    iterations = summary.iterations;
    converged = converged && summary.converged;
    benchmark::DoNotOptimize(s.theta.data());
  }
  st.counters["iterations"] = iterations;
  st.counters["converged"] = converged ? 1 : 0;
}
BENCHMARK(BM_SolvePose2000)->Unit(benchmark::kMicrosecond);

}  // namespace
