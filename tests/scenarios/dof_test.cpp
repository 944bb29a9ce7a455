#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/dof.hpp"
#include "scenarios/ground_truth.hpp"
#include "test_util.hpp"

using namespace lct;

namespace {
struct Figures {
  int spatial, planar, numeric;
};
Figures figures(const std::string& name) {
  const Scenario s = load_scenario(test::scenario_path(name));
  const GrueblerCount g = gruebler_count(s.mechanism);
  return {g.spatial, g.planar, numeric_dof(s.mechanism, ground_truth_state(s, 0)).dof};
}
}  // namespace

// Eq. 10 with N moving links; a revolute joint has f = 1, a point-on-line
// constraint counts as a joint with f = 4 (planar 2), point-on-point f = 3 (planar 1).
TEST_CASE("piston DOF: 3 links, 3 revolute joints, 2 points on the cylinder axis", "[scenarios]") {
  const Figures f = figures("piston");
  CHECK(f.spatial == 6 * 3 - (3 * (6 - 1) + 2 * (6 - 4)));  // 18 - 19 = -1
  CHECK(f.planar == 3 * 3 - (3 * (3 - 1) + 2 * (3 - 2)));   // 9 - 8 = 1
  CHECK(f.numeric == 1);
}

TEST_CASE("crank3 DOF: 7 links, 7 revolute joints, 6 points on 3 cylinder axes", "[scenarios]") {
  const Figures f = figures("crank3");
  CHECK(f.spatial == 6 * 7 - (7 * (6 - 1) + 6 * (6 - 4)));  // 42 - 47 = -5
  CHECK(f.planar == 3 * 7 - (7 * (3 - 1) + 6 * (3 - 2)));   // 21 - 20 = 1
  CHECK(f.numeric == 1);
}

TEST_CASE("pantograph DOF: two chains of S + 2 bars, 2S midpoints and an end on the midline, ends meeting", "[scenarios]") {
  std::ifstream in(test::source_dir() / "scenarios/pantograph/pantograph.dims.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const int S = nlohmann::json::parse(ss.str(), nullptr, true, true)["stages"].get<int>();
  const int N = 2 * (S + 2);        // moving links = revolute joints
  const int on_line = 2 * S + 1;    // crossing midpoints + one end on the midline
  const int on_point = 1;           // the two chains' ends
  const Figures f = figures("pantograph");
  CHECK(f.spatial == 6 * N - (N * (6 - 1) + on_line * (6 - 4) + on_point * (6 - 3)));  // S = 2: 48 - 53 = -5
  CHECK(f.planar == 3 * N - (N * (3 - 1) + on_line * (3 - 2) + on_point * (3 - 1)));   // S = 2: 24 - 23 = 1
  CHECK(f.numeric == 1);
}

TEST_CASE("fourbar DOF: 3 links, 3 revolute joints, the coupler meeting the rocker", "[scenarios]") {
  const Figures f = figures("fourbar");
  CHECK(f.spatial == 6 * 3 - (3 * (6 - 1) + 1 * (6 - 3)));  // 18 - 18 = 0
  CHECK(f.planar == 3 * 3 - (3 * (3 - 1) + 1 * (3 - 1)));   // 9 - 8 = 1
  CHECK(f.numeric == 1);
}
