#include <catch2/catch.hpp>
#include <cmath>

#include "core/se3.hpp"
#include "scenarios/scenario.hpp"
#include "test_util.hpp"

using namespace lct;

TEST_CASE("the four seed scenarios load without warnings", "[scenarios]") {
  for (const char* name : {"piston", "crank3", "pantograph", "fourbar"}) {
    INFO(name);
    const Scenario s = load_scenario(test::scenario_path(name));
    CHECK(s.name == name);
    CHECK(s.warnings.empty());
    CHECK(s.mechanism.name == name);
    CHECK(s.cameras.size() == 2);
    CHECK(s.link_meshes.size() == s.mechanism.links.size());
    std::size_t triangles = 0;
    for (std::size_t k = 0; k < s.link_meshes.size(); ++k) {
      CHECK(s.link_meshes[k].num_triangles() > 0);
      CHECK(s.link_meshes[k].normals.size() == s.link_meshes[k].positions.size());
      triangles += s.link_meshes[k].num_triangles();
    }
    CHECK(triangles < 6000);  // a few thousand triangles per mechanism
    CHECK(s.assembly.driving_joints.size() == 1);
    CHECK(s.motion.driving.size() == 1);
    CHECK(s.tracker.segmentation.lambda == Approx(0.05));
  }
}

TEST_CASE("piston: links, roles, joints and constraints as the seed mechanism says", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("piston"));
  REQUIRE(s.mechanism.num_links() == 4);
  CHECK(s.mechanism.links[0].name == "block");
  CHECK(s.mechanism.links[0].role == LinkRole::kStaticOccluder);
  for (int k = 1; k < 4; ++k) CHECK(s.mechanism.links[static_cast<std::size_t>(k)].role == LinkRole::kTracked);
  CHECK(s.mechanism.joints[0].name == "crank");
  CHECK(s.mechanism.joints[1].name == "rod");
  CHECK(s.mechanism.joints[2].name == "piston");
  CHECK(s.mechanism.constraints.size() == 2);
  for (const auto& c : s.mechanism.constraints) {
    CHECK(c.type == ConstraintType::kPointOnLine);
    CHECK(c.link_a == 3);
    CHECK(c.link_b == 0);
  }
  // White block, black moving parts.
  CHECK(s.link_meshes[0].base_color.minCoeff() > 0.8f);
  for (int k = 1; k < 4; ++k) CHECK(s.link_meshes[static_cast<std::size_t>(k)].base_color.maxCoeff() < 0.1f);
  CHECK(s.tracker.solver.fix_base);
  CHECK(s.motion.frames == 120);
  CHECK(s.gates.soft_hard_max_deg.value() == Approx(0.01));
}

TEST_CASE("presets override the file as a merge patch", "[scenarios]") {
  const Scenario piston = load_scenario(test::scenario_path("piston"), "piston");
  CHECK(piston.preset == "piston");
  CHECK(piston.motion.frames == 730);
  // The crank turns several times over the paper's 730 frames.
  CHECK(piston.motion.driving_values(729)[0] > 4 * 2 * M_PI);

  const Scenario plane = load_scenario(test::scenario_path("pantograph"), "pantograph-plane");
  CHECK(plane.motion.frames == 585);
  REQUIRE(plane.ground_plane.has_value());
  CHECK(plane.scene.background == Background::kPlain);
  CHECK(plane.scene.occluder.enabled);
  CHECK(plane.scene.occluder.start_frame == 485);
  CHECK(plane.gates.ground_plane_mean_mm.value() == Approx(6.0));
  CHECK(plane.gates.base_translation_rms_mm.value() == Approx(11.6));  // the preset's base gates
  CHECK(plane.gates.base_rotation_rms_deg.value() == Approx(10.7));
  // Leave and return: out of view 2 m aside on frames 10-29, back with the
  // crank 120 deg past its motion; recovery on, the leave-and-return gates.
  const Scenario lr = load_scenario(test::scenario_path("piston"), "piston-leave-return");
  CHECK(lr.motion.base_pose(9).translation().x() == Approx(0.0).margin(1e-12));
  for (int f : {10, 20, 29}) CHECK(lr.motion.base_pose(f).translation().x() == Approx(2.0));
  CHECK(lr.motion.base_pose(30).isApprox(lr.motion.base_pose(9), 1e-12));
  CHECK(lr.motion.driving_values(30)[0] - lr.motion.driving_values(29)[0] == Approx(122.5 * M_PI / 180.0));
  CHECK(lr.tracker.recovery);
  CHECK(lr.gates.min_recovered.value() == 1);
  CHECK(lr.gates.max_lost_frames.value() == 22);
  CHECK(lr.gates.tracked_joint_angle_rms_deg.value() == Approx(0.58));
  CHECK_FALSE(lr.gates.joint_angle_rms_deg.has_value());
  const auto lr_dir = test::scratch("save_leave_return");
  save_scenario(lr, lr_dir / "scenario.json");
  const Scenario lr2 = load_scenario(lr_dir / "scenario.json");
  CHECK(lr2.gates.min_recovered == lr.gates.min_recovered);
  CHECK(lr2.gates.tracked_joint_angle_rms_deg == lr.gates.tracked_joint_angle_rms_deg);
  // Still for the last 100 frames: driving value and base pose frozen.
  CHECK(plane.motion.driving_values(485)[0] == plane.motion.driving_values(584)[0]);
  CHECK(plane.motion.base_pose(485).isApprox(plane.motion.base_pose(584), 0.0));
  // Along the ground plane: the base height is constant.
  for (int f = 0; f < 585; f += 17) CHECK(plane.motion.base_pose(f).translation().z() == Approx(0.15).margin(1e-12));

  const Scenario free_motion = load_scenario(test::scenario_path("pantograph"), "pantograph-free");
  CHECK(free_motion.motion.frames == 250);
  CHECK(free_motion.scene.background == Background::kClutter);
  CHECK(free_motion.scene.distractors > 0);
  CHECK(!free_motion.ground_plane.has_value());
  CHECK(load_scenario(test::scenario_path("crank3"), "crank3").motion.frames == 360);
}

TEST_CASE("every preset of the seed scenarios loads without warnings", "[scenarios]") {
  for (const char* name : {"piston", "crank3", "pantograph", "fourbar"}) {
    const Scenario s = load_scenario(test::scenario_path(name));
    for (const std::string& preset : s.preset_names) {
      INFO(name << " preset " << preset);
      const Scenario p = load_scenario(test::scenario_path(name), preset);
      CHECK(p.warnings.empty());
      CHECK(p.link_meshes.size() == p.mechanism.links.size());
    }
  }
}

TEST_CASE("the growth presets: the pantograph with 4 stages, the piston with one camera", "[scenarios]") {
  const Scenario two = load_scenario(test::scenario_path("pantograph"), "pantograph-free");
  const Scenario four = load_scenario(test::scenario_path("pantograph"), "pantograph-free-4stage");
  // 2 stages: the bracket and 8 bars, 8 joints; 4 stages: 12 bars, 12 joints.
  CHECK(two.mechanism.num_links() == 9);
  CHECK(two.mechanism.num_joints() == 8);
  CHECK(four.mechanism.num_links() == 13);
  CHECK(four.mechanism.num_joints() == 12);
  CHECK(four.mechanism.constraints.size() > two.mechanism.constraints.size());
  // The same motion, scene and cameras as pantograph-free.
  CHECK(four.motion.frames == two.motion.frames);
  CHECK(four.motion.base_pose(77).isApprox(two.motion.base_pose(77), 0.0));
  CHECK(four.motion.driving_values(77)[0] == two.motion.driving_values(77)[0]);
  REQUIRE(four.cameras.size() == two.cameras.size());
  CHECK(four.cameras[1].camera.T_cam_world.isApprox(two.cameras[1].camera.T_cam_world, 0.0));
  CHECK_FALSE(four.tracker.solver.fix_base);

  const Scenario stereo = load_scenario(test::scenario_path("piston"));
  const Scenario one = load_scenario(test::scenario_path("piston"), "piston-1cam");
  REQUIRE(one.cameras.size() == 1);
  CHECK(one.cameras[0].name == "cam0");
  CHECK(one.cameras[0].camera.T_cam_world.isApprox(stereo.cameras[0].camera.T_cam_world, 0.0));
  CHECK(one.cameras[0].camera.K.isApprox(stereo.cameras[0].camera.K, 0.0));
}

TEST_CASE("an unknown preset names the ones on offer", "[scenarios]") {
  try {
    load_scenario(test::scenario_path("piston"), "nope");
    FAIL("expected an InputError");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    CHECK(what.find("scenario.json: presets: unknown preset 'nope'") != std::string::npos);
    CHECK(what.find("piston") != std::string::npos);
  }
}

TEST_CASE("base keyframes follow the SE(3) geodesic and hold outside", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("pantograph"), "pantograph-free");
  const auto& keys = s.motion.base_keyframes;
  REQUIRE(keys.size() >= 2);
  CHECK(s.motion.base_pose(0).isApprox(keys.front().T_world_base, 1e-12));
  CHECK(s.motion.base_pose(50).isApprox(keys[1].T_world_base, 1e-12));
  CHECK(s.motion.base_pose(100000).isApprox(keys.back().T_world_base, 1e-12));
  // Midway: T_a exp(½ log(T_a⁻¹ T_b)), whose square brings T_a to T_b.
  const SE3 mid = s.motion.base_pose(25);
  const SE3 half = keys[0].T_world_base.inverse() * mid;
  CHECK((keys[0].T_world_base * half * half).isApprox(keys[1].T_world_base, 1e-9));
}

TEST_CASE("look-at cameras use OpenCV axes: z to the target, y down", "[scenarios]") {
  const SE3 T = look_at_T_cam_world(Vec3(0, -1, 0), Vec3(0, 0, 0), Vec3(0, 0, 1));
  CHECK((T * Vec3(0, 0, 0)).isApprox(Vec3(0, 0, 1)));
  CHECK((T.linear() * Vec3(0, 0, 1)).isApprox(Vec3(0, -1, 0)));  // world up is image up (−y)
  CHECK((T.linear() * Vec3(1, 0, 0)).isApprox(Vec3(1, 0, 0)));   // world +x is image right
  CHECK_THROWS_AS(look_at_T_cam_world(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 0, 1)), std::invalid_argument);
}

TEST_CASE("save_scenario writes what load_scenario reads back", "[scenarios]") {
  for (const char* name : {"piston", "pantograph"}) {
    INFO(name);
    const Scenario a = load_scenario(test::scenario_path(name), name == std::string("piston") ? "piston" : "pantograph-plane");
    const auto dir = test::scratch(std::string("save_") + name);
    save_scenario(a, dir / "scenario.json");
    const Scenario b = load_scenario(dir / "scenario.json");
    CHECK(b.warnings.empty());
    CHECK(b.name == a.name);
    CHECK(b.preset == a.preset);
    CHECK(b.mechanism.num_links() == a.mechanism.num_links());
    for (int j = 0; j < a.mechanism.num_joints(); ++j) {
      CHECK((b.mechanism.joints[static_cast<std::size_t>(j)].xi - a.mechanism.joints[static_cast<std::size_t>(j)].xi).norm() < 1e-15);
    }
    for (std::size_t c = 0; c < a.mechanism.constraints.size(); ++c) {
      CHECK((b.mechanism.constraints[c].line_b.m - a.mechanism.constraints[c].line_b.m).norm() < 1e-15);
      CHECK((b.mechanism.constraints[c].p_a - a.mechanism.constraints[c].p_a).norm() == 0.0);
    }
    CHECK(b.link_mesh_files == a.link_mesh_files);
    CHECK(b.assembly.guess_gain == a.assembly.guess_gain);
    CHECK(b.motion.frames == a.motion.frames);
    for (int f : {0, 7, 100, 300, 500, 584}) {
      CHECK(b.motion.driving_values(f) == a.motion.driving_values(f));
      CHECK(b.motion.base_pose(f).isApprox(a.motion.base_pose(f), 1e-15));
    }
    for (std::size_t i = 0; i < a.cameras.size(); ++i) {
      CHECK(b.cameras[i].camera.K == a.cameras[i].camera.K);
      CHECK(b.cameras[i].camera.T_cam_world.isApprox(a.cameras[i].camera.T_cam_world, 0.0));
      CHECK(b.cameras[i].distortion == a.cameras[i].distortion);
    }
    CHECK(b.scene.seed == a.scene.seed);
    CHECK(b.scene.occluder.enabled == a.scene.occluder.enabled);
    CHECK(b.ground_plane.has_value() == a.ground_plane.has_value());
    CHECK(b.tracker.solver.constraint_weight == a.tracker.solver.constraint_weight);
    CHECK(b.gates.ground_plane_mean_mm == a.gates.ground_plane_mean_mm);
    CHECK(b.gates.joint_angle_rms_deg == a.gates.joint_angle_rms_deg);
    CHECK(b.gates.base_translation_rms_mm == a.gates.base_translation_rms_mm);
    CHECK(b.gates.base_rotation_rms_deg == a.gates.base_rotation_rms_deg);
  }
}
