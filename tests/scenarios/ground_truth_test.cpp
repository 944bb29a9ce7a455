#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/kinematics.hpp"
#include "scenarios/ground_truth.hpp"
#include "scenarios/state_io.hpp"
#include "test_util.hpp"

using namespace lct;

namespace {

nlohmann::json dims(const std::string& name) {
  std::ifstream in(test::source_dir() / "scenarios" / name / (name + ".dims.json"));
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str(), nullptr, true, true);
}

double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

State solve(const Scenario& s, double driving) {
  VecX d(1);
  d[0] = driving;
  return assemble_from_guess(s.mechanism, s.assembly, s.motion.base_pose(0), d, "test");
}

/// Closed-form slider-crank, written independently of the mechanism file: crank
/// about +y through the origin, cylinder axis +z through x = 0, the pin at
/// phase φ at (r sin(θ+φ), r cos(θ+φ)) in (x, z). The rod's absolute rotation
/// about +y is the angle from its zero-configuration direction d0 to d.
struct SliderCrank {
  double r, l;
  double rod_absolute(double theta, double phase) const {
    const auto dir_angle = [&](double a) {
      const double px = r * std::sin(a), pz = r * std::cos(a);
      const double wz = pz + std::sqrt(l * l - px * px);
      return std::atan2(-px, wz - pz);  // atan2(d.x, d.z)
    };
    return dir_angle(theta + phase) - dir_angle(phase);
  }
};

}  // namespace

TEST_CASE("piston ground truth matches the closed-form slider-crank over a full revolution", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("piston"));
  const nlohmann::json d = dims("piston");
  const SliderCrank sc{0.5e-3 * d["stroke_mm"].get<double>(), 1e-3 * d["rod_length_mm"].get<double>()};
  double worst = 0.0, worst_dev = 0.0;
  for (int i = 0; i <= 360; ++i) {
    const double theta = 2.0 * M_PI * i / 360.0;
    const State st = solve(s, theta);
    const double psi = sc.rod_absolute(theta, 0.0);
    worst = std::max({worst, std::abs(wrap(st.theta[0] - theta)), std::abs(wrap(st.theta[1] - (psi - theta))),
                      std::abs(wrap(st.theta[2] + psi))});
    worst_dev = std::max(worst_dev, make_state_frame(s.mechanism, st, i).constraint_deviation_m);
  }
  CHECK(worst < 1e-9);
  CHECK(worst_dev < 1e-9);
  // Several turns (continuous crank values) give the same relative angles.
  const State late = solve(s, 6 * M_PI + 1.0);
  CHECK(std::abs(wrap(late.theta[1] - (sc.rod_absolute(1.0, 0.0) - 1.0))) < 1e-9);
  CHECK(late.theta[0] == 6 * M_PI + 1.0);
}

TEST_CASE("crank3 ground truth matches three slider-cranks with pins 120 deg apart", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("crank3"));
  const nlohmann::json d = dims("crank3");
  const SliderCrank sc{0.5e-3 * d["stroke_mm"].get<double>(), 1e-3 * d["rod_length_mm"].get<double>()};
  const std::vector<double> phases = d["pin_phases_deg"].get<std::vector<double>>();
  REQUIRE(phases.size() == 3);
  REQUIRE(s.mechanism.num_joints() == 7);
  double worst = 0.0, worst_dev = 0.0;
  for (int i = 0; i < 360; i += 3) {
    const double theta = 2.0 * M_PI * i / 360.0;
    const State st = solve(s, theta);
    for (int c = 0; c < 3; ++c) {
      const int rod = s.mechanism.links[static_cast<std::size_t>(2 + 2 * c)].name == "rod" + std::to_string(c + 1) ? 1 + 2 * c : -1;
      REQUIRE(rod > 0);
      const double psi = sc.rod_absolute(theta, phases[static_cast<std::size_t>(c)] * M_PI / 180.0);
      worst = std::max({worst, std::abs(wrap(st.theta[rod] - (psi - theta))), std::abs(wrap(st.theta[rod + 1] + psi))});
    }
    worst_dev = std::max(worst_dev, make_state_frame(s.mechanism, st, i).constraint_deviation_m);
  }
  CHECK(worst < 1e-9);
  CHECK(worst_dev < 1e-9);
}

TEST_CASE("pantograph ground truth matches the lazy-tongs closed form 1 deg away from the ends", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("pantograph"));
  const nlohmann::json d = dims("pantograph");
  const int S = d["stages"].get<int>();
  const double L = 1e-3 * d["bar_length_mm"].get<double>();
  REQUIRE(s.mechanism.num_joints() == 2 * (S + 2));
  const int a_end = s.mechanism.num_joints() / 2;  // link index of a{S+1}
  double worst = 0.0, worst_dev = 0.0, worst_ext = 0.0;
  for (double deg = 1.0; deg <= 89.0; deg += 0.5) {
    const double phi = deg * M_PI / 180.0;
    const State st = solve(s, phi);
    // Bar k of chain a has absolute angle (−1)^k φ: relative 2(−1)^k φ; chain b mirrors it.
    for (int k = 0; k <= S + 1; ++k) {
      const double rel = k == 0 ? phi : 2.0 * ((k % 2) ? -1.0 : 1.0) * phi;
      worst = std::max({worst, std::abs(wrap(st.theta[k] - rel)), std::abs(wrap(st.theta[S + 2 + k] + rel))});
    }
    // The end meets the midline at (S + 1) L cos φ from the bracket pivot.
    ChainData data = make_chain_data(s.mechanism);
    forward_kinematics(s.mechanism, st, data);
    const Vec3 end_base = st.T_world_base.inverse() * (data.T_world_link[static_cast<std::size_t>(a_end)] * Vec3((S + 1) * L, 0, 0));
    worst_ext = std::max(worst_ext, (end_base - Vec3((S + 1) * L * std::cos(phi), 0, 0)).norm());
    worst_dev = std::max(worst_dev, make_state_frame(s.mechanism, st, 0).constraint_deviation_m);
  }
  CHECK(worst < 1e-9);
  CHECK(worst_ext < 1e-9);
  CHECK(worst_dev < 1e-9);
}

TEST_CASE("ground truth of every frame satisfies the constraints and does not depend on frame order", "[scenarios]") {
  for (const char* name : {"piston", "crank3", "pantograph", "fourbar"}) {
    INFO(name);
    const Scenario s = load_scenario(test::scenario_path(name));
    std::vector<State> forward;
    for (int f = 0; f < s.motion.frames; f += 7) forward.push_back(ground_truth_state(s, f));
    std::size_t i = forward.size();
    for (int f = ((s.motion.frames - 1) / 7) * 7; f >= 0; f -= 7) {
      const State st = ground_truth_state(s, f);
      --i;
      CHECK(st.theta == forward[i].theta);  // bit for bit
      CHECK(st.T_world_base.matrix() == forward[i].T_world_base.matrix());
      CHECK(make_state_frame(s.mechanism, st, f).constraint_deviation_m < 1e-9);
      CHECK(st.theta[s.assembly.driving_joints[0]] == s.motion.driving_values(f)[0]);
    }
  }
}

TEST_CASE("fourbar keeps its open branch over a full crank turn", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("fourbar"));
  // The coupler-rocker joint C stays above the ground line (base z > 0).
  for (int deg = 0; deg <= 360; deg += 15) {
    const State st = solve(s, -deg * M_PI / 180.0);
    ChainData data = make_chain_data(s.mechanism);
    forward_kinematics(s.mechanism, st, data);
    const Vec3 c_base = st.T_world_base.inverse() * (data.T_world_link[3] * Vec3(0.150, 0, 0));
    CHECK(c_base.z() > 0.0);
  }
}

TEST_CASE("an unreachable configuration is an error naming the frame", "[scenarios]") {
  Scenario s = load_scenario(test::scenario_path("piston"));
  // Move the cylinder axis further from the crank than the rod can reach.
  for (Constraint& c : s.mechanism.constraints) c.line_b = PluckerLine::from_point_direction(Vec3(0.5, 0, 0), Vec3::UnitZ());
  try {
    ground_truth_state(s, 3);
    FAIL("expected an InputError");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    CHECK(what.find("frame 3") != std::string::npos);
    CHECK(what.find("cannot be assembled at crank = 7.5 deg") != std::string::npos);
  }
}
