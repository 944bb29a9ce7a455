#include "core/mechanism.hpp"

#include <cmath>

#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "tests/core/test_mechanisms.hpp"

using namespace lct;
using Catch::Matchers::Contains;

TEST_CASE("wrap_angle maps angles into the interval from -pi (open) to pi (closed)", "[mechanism]") {
  const double pi = M_PI;
  CHECK(wrap_angle(0.0) == 0.0);
  CHECK(wrap_angle(pi) == Approx(pi));
  CHECK(wrap_angle(-pi) == Approx(pi));
  CHECK(wrap_angle(3 * pi + 0.1) == Approx(-pi + 0.1));
  CHECK(wrap_angle(6 * pi + 0.25) == Approx(0.25));
  CHECK(wrap_angle(-0.3 - 4 * pi) == Approx(-0.3));
}

TEST_CASE("joint_difference wraps a revolute joint's difference, not a prismatic one's", "[mechanism]") {
  Joint revolute, prismatic;
  revolute.type = JointType::kRevolute;
  prismatic.type = JointType::kPrismatic;
  CHECK(joint_difference(revolute, 0.1, 0.3) == Approx(0.2));
  CHECK(joint_difference(revolute, 3.0, -3.0) == Approx(2.0 * M_PI - 6.0));  // across ±π the short way
  CHECK(joint_difference(revolute, 0.0, 4.0 * M_PI + 0.5) == Approx(0.5));
  CHECK(joint_difference(prismatic, 3.0, -3.0) == Approx(-6.0));
  CHECK(joint_difference(prismatic, 0.0, 4.0 * M_PI + 0.5) == Approx(4.0 * M_PI + 0.5));
}

TEST_CASE("validate accepts the test mechanisms", "[mechanism]") {
  CHECK_NOTHROW(validate(test::slider_crank()));
  CHECK_NOTHROW(validate(test::three_joint_chain()));
  std::mt19937 rng(31);
  CHECK_NOTHROW(validate(test::random_tree(rng, 13)));
}

TEST_CASE("validate rejects cycles and forward references in the parent list",
          "[mechanism][bad_input]") {
  Mechanism m = test::slider_crank();
  m.links[2].parent = 3;  // forward reference: 2 -> 3 -> 2 would be a cycle
  CHECK_THROWS_AS(validate(m), InputError);
  CHECK_THROWS_WITH(validate(m), Contains("links[2] 'rod'.parent") && Contains("cycle") &&
                                     Contains("got 3"));
  m.links[2].parent = 2;  // own index
  CHECK_THROWS_WITH(validate(m), Contains("links[2] 'rod'.parent"));
  m = test::slider_crank();
  m.links[0].parent = 1;
  CHECK_THROWS_WITH(validate(m), Contains("links[0]") && Contains("root"));
}

TEST_CASE("validate rejects zero, non-unit and non-finite joint axes", "[mechanism][bad_input]") {
  Mechanism m = test::slider_crank();
  m.joints[1].xi.head<3>().setZero();
  CHECK_THROWS_WITH(validate(m), Contains("joints[1] 'rod'.axis") && Contains("unit"));
  m = test::slider_crank();
  m.joints[0].xi[4] = NAN;
  CHECK_THROWS_WITH(validate(m), Contains("joints[0] 'crank'.twist") && Contains("non-finite"));
  m = test::slider_crank();
  m.joints[2].type = JointType::kPrismatic;
  CHECK_THROWS_WITH(validate(m), Contains("joints[2] 'piston'.axis") && Contains("prismatic"));
  m.joints[2].xi = Twist::Zero();
  CHECK_THROWS_WITH(validate(m), Contains("joints[2] 'piston'.axis") && Contains("unit direction"));
}

TEST_CASE("validate rejects mismatched sizes, bad links and bad constraint lines",
          "[mechanism][bad_input]") {
  Mechanism m = test::slider_crank();
  m.joints.pop_back();
  CHECK_THROWS_WITH(validate(m), Contains("joints") && Contains("expected one joint per non-root link (3), got 2"));
  m = test::slider_crank();
  m.constraints[1].link_a = 7;
  CHECK_THROWS_WITH(validate(m), Contains("constraints[1] 'piston_axis_1'.link_a") &&
                                     Contains("unknown link index 7"));
  m = test::slider_crank();
  m.constraints[0].line_b.n = Vec3::Zero();
  CHECK_THROWS_WITH(validate(m), Contains("constraints[0] 'piston_axis_0'.line"));
  m = test::slider_crank();
  m.constraints[0].p_a.x() = INFINITY;
  CHECK_THROWS_WITH(validate(m), Contains("constraints[0]") && Contains("non-finite point"));
  m = test::slider_crank();
  m.links[3].T_base_link_zero.translation().y() = NAN;
  CHECK_THROWS_WITH(validate(m), Contains("links[3] 'piston'") && Contains("non-finite pose"));
  m = test::slider_crank();
  m.joints[0].lower = 1.0;
  m.joints[0].upper = -1.0;
  CHECK_THROWS_WITH(validate(m), Contains("joints[0] 'crank'.limits"));
  m = Mechanism{};
  CHECK_THROWS_WITH(validate(m), Contains("at least one link"));
}
