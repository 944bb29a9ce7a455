#include "core/assembly.hpp"

#include <catch2/catch.hpp>
#include <cstring>

#include "core/constraints.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "tests/core/test_mechanisms.hpp"

using namespace lct;
using Catch::Matchers::Contains;

namespace {

constexpr double kDeg = M_PI / 180.0;

AssemblyResult assemble_crank(const Mechanism& model, double phi) {
  VecX drive(1);
  drive << phi;
  return assemble(model, SE3::Identity(), {0}, drive, VecX::Zero(3));
}

bool same_bits(const VecX& a, const VecX& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

TEST_CASE("assembled slider-crank matches its closed form over a full revolution", "[assembly]") {
  const test::SliderCrankDims dims;
  const Mechanism model = test::slider_crank(dims);
  ChainData data = make_chain_data(model);
  double worst_rad = 0.0;
  for (int deg = 0; deg <= 360; ++deg) {
    const double phi = deg * kDeg;
    const AssemblyResult res = assemble_crank(model, phi);
    INFO("phi = " << deg << " deg: " << res.message);
    REQUIRE(res.converged);
    CHECK(res.residual_m <= 1e-12);
    const Vec3 expected = test::slider_crank_closed_form(dims, phi);
    worst_rad = std::max(worst_rad, (res.state.theta - expected).cwiseAbs().maxCoeff());
    CHECK(res.state.theta[0] == phi);  // the driving joint is set exactly
    forward_kinematics(model, res.state, data);
    // The wrist pin is on the cylinder axis at y = r cos φ + sqrt(l² − r² sin² φ).
    const double y = dims.crank * std::cos(phi) +
                     std::sqrt(dims.rod * dims.rod - std::pow(dims.crank * std::sin(phi), 2));
    CHECK(data.T_world_link[3].translation().x() == Approx(0.0).margin(1e-12));
    CHECK(data.T_world_link[3].translation().y() == Approx(y).margin(1e-12));
    CHECK(constraint_deviation(model, data) <= 1e-12);
  }
  CHECK(worst_rad < 1e-9);
}

TEST_CASE("assembled two-stage scissor matches its closed form away from the singular ends",
          "[assembly]") {
  const test::ScissorDims dims;
  const Mechanism model = test::scissor(dims);
  ChainData data = make_chain_data(model);
  double worst_rad = 0.0;
  // Drive B0 (the relative angle of the first crossing): θ_B0 = −2(α − α0).
  for (int deg = 1; deg <= 89; ++deg) {
    const double alpha = deg * kDeg;
    const Eigen::Vector4d expected = test::scissor_closed_form(dims, alpha);
    VecX drive(1);
    drive << expected[1];
    const AssemblyResult res = assemble(model, SE3::Identity(), {1}, drive, VecX::Zero(4));
    INFO("alpha = " << deg << " deg: " << res.message);
    REQUIRE(res.converged);
    worst_rad = std::max(worst_rad, (res.state.theta - VecX(expected)).cwiseAbs().maxCoeff());
    forward_kinematics(model, res.state, data);
    // Far end of A1: (3a cos α, −a sin α).
    const double a = dims.half_length;
    const Vec3 far_end_zero(3 * a * std::cos(dims.alpha0), -a * std::sin(dims.alpha0), 0);
    const Vec3 far_end = data.T_world_link[3] * far_end_zero;
    CHECK((far_end - Vec3(3 * a * std::cos(alpha), -a * std::sin(alpha), 0)).norm() < 1e-12);
  }
  CHECK(worst_rad < 1e-9);
}

TEST_CASE("assembly is deterministic: frame k does not depend on earlier frames", "[assembly]") {
  const Mechanism model = test::slider_crank();
  const double phi_k = 137.0 * kDeg;
  const AssemblyResult alone = assemble_crank(model, phi_k);
  for (int deg = 0; deg < 720; deg += 37) assemble_crank(model, deg * kDeg);
  const AssemblyResult after_others = assemble_crank(model, phi_k);
  REQUIRE(alone.converged);
  CHECK(same_bits(alone.state.theta, after_others.state.theta));
  CHECK(alone.iterations == after_others.iterations);
}

TEST_CASE("assembly follows a crank through several turns continuously", "[assembly]") {
  const Mechanism model = test::slider_crank();
  const double phi = 6 * M_PI + 0.3;
  const AssemblyResult res = assemble_crank(model, phi);
  REQUIRE(res.converged);
  const Vec3 expected = test::slider_crank_closed_form({}, phi);
  // The rod joint keeps turning with the crank: θ_rod = ψ − φ, not wrapped.
  CHECK((res.state.theta - expected).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("an unreachable assembly is reported, not thrown", "[assembly]") {
  test::SliderCrankDims dims;
  dims.crank = 0.05;
  dims.rod = 0.03;  // the rod cannot reach the cylinder axis when r sin φ > l
  const Mechanism model = test::slider_crank(dims);
  AssemblyResult res;
  REQUIRE_NOTHROW(res = assemble_crank(model, 90.0 * kDeg));
  CHECK_FALSE(res.converged);
  CHECK(res.residual_m > 1e-3);
  CHECK_THAT(res.message, Contains("slider_crank") && Contains("failed at continuation step"));
}

TEST_CASE("assemble rejects bad sizes, indices and non-finite numbers", "[assembly][bad_input]") {
  const Mechanism model = test::slider_crank();
  VecX one(1);
  one << 0.5;
  CHECK_THROWS_AS(assemble(model, SE3::Identity(), {0}, one, VecX::Zero(2)), InputError);
  CHECK_THROWS_WITH(assemble(model, SE3::Identity(), {0}, one, VecX::Zero(2)),
                    Contains("initial_theta has 2 values") && Contains("3 joints"));
  CHECK_THROWS_WITH(assemble(model, SE3::Identity(), {3}, one, VecX::Zero(3)),
                    Contains("driving_joints[0] = 3 is outside 0..2"));
  CHECK_THROWS_WITH(assemble(model, SE3::Identity(), {0, 1}, one, VecX::Zero(3)),
                    Contains("2 driving joints but 1 driving values"));
  VecX two(2);
  two << 0.1, 0.2;
  CHECK_THROWS_WITH(assemble(model, SE3::Identity(), {1, 1}, two, VecX::Zero(3)),
                    Contains("listed twice"));
  VecX nan_drive(1);
  nan_drive << NAN;
  CHECK_THROWS_WITH(assemble(model, SE3::Identity(), {0}, nan_drive, VecX::Zero(3)),
                    Contains("driving_values has non-finite"));
  AssemblyOptions bad;
  bad.tolerance_m = 0.0;
  CHECK_THROWS_WITH(assemble(model, SE3::Identity(), {0}, one, VecX::Zero(3), bad),
                    Contains("tolerance_m > 0"));
}
