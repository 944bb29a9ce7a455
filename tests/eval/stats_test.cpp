#include "eval/stats.hpp"

#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

using namespace lct;
using namespace lct::eval;

TEST_CASE("compute_stats against hand-computed values", "[stats]") {
  const Stats s = compute_stats({1.0, 2.0, 3.0, 4.0});
  CHECK(s.count == 4);
  CHECK(s.mean == Approx(2.5));
  CHECK(s.rms == Approx(std::sqrt(30.0 / 4.0)));
  CHECK(s.max == 4.0);
  CHECK(s.median == Approx(2.5));
  CHECK(s.p95 == Approx(3.85));  // position 0.95 * 3 = 2.85 between 3 and 4
  CHECK(compute_stats({}).count == 0);
  CHECK_THROWS_AS(compute_stats({1.0, std::nan("")}), std::invalid_argument);
}

TEST_CASE("rotation_angle_between is the angle of the relative rotation", "[stats]") {
  const Mat3 Ra = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (double angle : {1e-9, 1e-4, 0.3, 2.0, 3.1}) {
    const Mat3 Rb = Ra * Eigen::AngleAxisd(angle, Vec3(-1, 0.5, 2).normalized()).toRotationMatrix();
    // R_a^T R_b carries ~1e-16 of roundoff, so 1e-9 rad is known to ~1e-7 relative.
    CHECK(rotation_angle_between(Ra, Rb) == Approx(angle).epsilon(1e-9).margin(1e-15));
  }
}
