#include "core/plucker.hpp"

#include <catch2/catch.hpp>
#include <random>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "tests/core/test_mechanisms.hpp"

using namespace lct;
using Catch::Matchers::Contains;

TEST_CASE("Plucker lines from points: unit n, n.m = 0, both points on the line", "[plucker]") {
  std::mt19937 rng(11);
  for (int i = 0; i < 50; ++i) {
    const Vec3 a = test::random_vec3(rng, 1.0);
    const Vec3 b = test::random_vec3(rng, 1.0);
    const PluckerLine line = PluckerLine::from_points(a, b);
    CHECK(std::abs(line.n.norm() - 1.0) < 1e-15);
    CHECK(std::abs(line.n.dot(line.m)) < 1e-15);
    CHECK(distance(line, a) < 1e-15);
    CHECK(distance(line, b) < 1e-15);
    CHECK(distance(line, 0.3 * a + 0.7 * b) < 1e-15);
    const PluckerLine same = PluckerLine::from_point_direction(b, 2.5 * (b - a));
    CHECK((same.n - line.n).norm() < 1e-15);
    CHECK((same.m - line.m).norm() < 1e-15);
  }
}

TEST_CASE("Plucker distance, closest point and point_on_line identities", "[plucker]") {
  std::mt19937 rng(12);
  for (int i = 0; i < 50; ++i) {
    const Vec3 p = test::random_vec3(rng, 1.0);
    const Vec3 d = test::random_unit(rng);
    const PluckerLine line = PluckerLine::from_point_direction(p, d);
    // A point at a known offset perpendicular to the line.
    Vec3 perp = d.cross(test::random_unit(rng)).normalized();
    const double offset = 0.37;
    const Vec3 x = p + 0.8 * d + offset * perp;
    CHECK(std::abs(distance(line, x) - offset) < 1e-14);
    CHECK((closest_point(line, x) - (p + 0.8 * d)).norm() < 1e-14);
    CHECK(std::abs(distance(line, closest_point(line, x))) < 1e-15);
    // n × m is on the line and perpendicular to n: the point closest to the origin.
    const Vec3 o = point_on_line(line);
    CHECK(distance(line, o) < 1e-15);
    CHECK(std::abs(o.dot(line.n)) < 1e-15);
    CHECK((closest_point(line, Vec3::Zero()) - o).norm() < 1e-15);
    // The residual is perpendicular to n and its norm is the distance.
    CHECK(std::abs(residual(line, x).dot(line.n)) < 1e-14);
  }
}

TEST_CASE("Plucker transform maps the line of transformed points", "[plucker]") {
  std::mt19937 rng(13);
  for (int i = 0; i < 50; ++i) {
    const Vec3 a = test::random_vec3(rng, 1.0);
    const Vec3 b = test::random_vec3(rng, 1.0);
    const SE3 T_b_a = test::random_pose(rng, 3.0, 1.0);
    const PluckerLine line_b = transform(T_b_a, PluckerLine::from_points(a, b));
    const PluckerLine expected = PluckerLine::from_points(T_b_a * a, T_b_a * b);
    CHECK((line_b.n - expected.n).norm() < 1e-14);
    CHECK((line_b.m - expected.m).norm() < 1e-14);
    // Distances are invariant under rigid motion.
    const Vec3 x = test::random_vec3(rng, 1.0);
    CHECK(std::abs(distance(line_b, T_b_a * x) - distance(PluckerLine::from_points(a, b), x)) <
          1e-14);
    // Transforming back gives the original line.
    const PluckerLine back = transform(T_b_a.inverse(), line_b);
    CHECK((back.m - PluckerLine::from_points(a, b).m).norm() < 1e-14);
  }
}

TEST_CASE("Plucker constructors reject zero-length and non-finite input", "[plucker][bad_input]") {
  const Vec3 a(1, 2, 3);
  CHECK_THROWS_AS(PluckerLine::from_points(a, a), InputError);
  CHECK_THROWS_WITH(PluckerLine::from_points(a, a),
                    Contains("from_points") && Contains("direction"));
  CHECK_THROWS_WITH(PluckerLine::from_points(a, Vec3(NAN, 0, 0)),
                    Contains("second point") && Contains("finite"));
  CHECK_THROWS_WITH(PluckerLine::from_point_direction(a, Vec3::Zero()),
                    Contains("from_point_direction: direction"));
  CHECK_THROWS_WITH(PluckerLine::from_point_direction(Vec3(INFINITY, 0, 0), Vec3::UnitX()),
                    Contains("from_point_direction: point"));
  CHECK_THROWS_AS(PluckerLine::from_point_direction(a, Vec3(0, 0, NAN)), InputError);
}
