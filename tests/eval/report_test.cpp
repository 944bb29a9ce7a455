// report.json math on hand-made state files: known offsets give known rms /
// max, wrapping at ±180°, frame 0 left out, lost frames counted, prismatic
// joints in mm, ground-plane deviation, constraint deviation recomputed from
// the state, no-gt mode, mismatched inputs, and the gates.
#include "eval/report.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>

#include "core/error.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"

using namespace lct;
using namespace lct::eval;

namespace {

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180.0; }

/// base → arm (revolute about world z through the origin) → slide (prismatic
/// along the arm's x). Constraint: the arm's point (0.1, 0, 0) on the base's x axis.
Mechanism test_mechanism() {
  Mechanism m;
  m.name = "testarm";
  m.links.push_back({"base", -1, SE3::Identity(), LinkRole::kStaticOccluder});
  m.links.push_back({"arm", 0, SE3::Identity(), LinkRole::kTracked});
  m.links.push_back({"slide", 1, SE3::Identity(), LinkRole::kTracked});
  Joint arm;
  arm.name = "arm";
  arm.xi << 0, 0, 1, 0, 0, 0;
  Joint slide;
  slide.name = "slide";
  slide.type = JointType::kPrismatic;
  slide.xi << 0, 0, 0, 1, 0, 0;
  m.joints = {arm, slide};
  Constraint c;
  c.name = "tip_on_x";
  c.link_a = 1;
  c.p_a = Vec3(0.1, 0, 0);
  c.link_b = 0;
  c.line_b = PluckerLine::from_point_direction(Vec3::Zero(), Vec3::UnitX());
  m.constraints = {c};
  return m;
}

StateFrame frame_at(const Mechanism& m, int index, double arm_rad, double slide_m, const Vec3& base_t = Vec3::Zero()) {
  State s;
  s.T_world_base = SE3::Identity();
  s.T_world_base.translation() = base_t;
  s.theta = VecX(2);
  s.theta << arm_rad, slide_m;
  return make_state_frame(m, s, index);
}

/// gt: arm at 10° per frame (continuous, past 180°), slide at 1 mm per frame.
StateFile make_gt(const Mechanism& m, int frames) {
  StateFile f = make_state_file(m);
  for (int i = 0; i < frames; ++i) f.frames.push_back(frame_at(m, i, deg(10.0 * i), 0.001 * i));
  return f;
}

std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(LCTRACK_TEST_TMP) / ("eval_report_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// test_mechanism's links with a few vertices each, seen by one 640x480
/// camera 0.5 m away: the static base's vertex far out (it must not count);
/// the arm's tip moves 10 deg per frame on a 0.1 m radius under make_gt;
/// the slide's vertex slides with it.
Scenario one_camera_scenario(const Mechanism& m) {
  Scenario sc;
  sc.mechanism = m;
  sc.link_meshes.resize(3);
  sc.link_meshes[0].positions = {Eigen::Vector3f(1.0f, 0.0f, 0.0f)};
  sc.link_meshes[1].positions = {Eigen::Vector3f(0.1f, 0.0f, 0.0f), Eigen::Vector3f(0.02f, 0.0f, 0.0f)};
  sc.link_meshes[2].positions = {Eigen::Vector3f(0.0f, 0.01f, 0.0f)};
  CameraSpec cam;
  cam.camera.K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  cam.camera.width = 640;
  cam.camera.height = 480;
  cam.camera.T_cam_world = SE3::Identity();
  cam.camera.T_cam_world.linear() = Eigen::AngleAxisd(0.3, Vec3::UnitX()).toRotationMatrix();
  cam.camera.T_cam_world.translation() = Vec3(0.01, -0.02, 0.5);
  sc.cameras = {cam};
  return sc;
}

}  // namespace

TEST_CASE("known joint offsets give known rms and max, frame 0 is left out", "[report]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 5);
  StateFile track = gt;
  // Frame 0 is wildly wrong: it must not enter any statistic.
  track.frames[0] = frame_at(m, 0, deg(90.0), 0.5);
  // Arm errors +1, -2, +2, -1 deg; slide errors 1, 0, 0, -3 mm.
  const double arm_err[] = {0, 1, -2, 2, -1};
  const double slide_err_mm[] = {0, 1, 0, 0, -3};
  for (int i = 1; i < 5; ++i) {
    track.frames[i] = frame_at(m, i, deg(10.0 * i + arm_err[i]), 0.001 * i + slide_err_mm[i] / 1000.0);
  }
  const TrackFigures t = evaluate_track(m, track, &gt, std::nullopt);
  CHECK(t.frames == 5);
  CHECK(t.evaluated_frames == 4);
  REQUIRE(t.joint_angle_error_deg);
  CHECK(t.joint_angle_error_deg->rms == Approx(std::sqrt((1 + 4 + 4 + 1) / 4.0)));
  CHECK(t.joint_angle_error_deg->max == Approx(2.0));
  REQUIRE(t.joint_angle_per_joint_deg.size() == 1);
  CHECK(t.joint_angle_per_joint_deg[0].first == "arm");
  CHECK(t.joint_angle_per_joint_deg[0].second.max == Approx(2.0));
  REQUIRE(t.joint_offset_per_joint_mm.size() == 1);
  CHECK(t.joint_offset_per_joint_mm[0].first == "slide");
  REQUIRE(t.joint_offset_error_mm);
  CHECK(t.joint_offset_error_mm->rms == Approx(std::sqrt((1 + 9) / 4.0)));
  CHECK(t.joint_offset_error_mm->max == Approx(3.0));
  REQUIRE(t.base_translation_error_mm);
  CHECK(t.base_translation_error_mm->max == Approx(0.0).margin(1e-12));
  CHECK_FALSE(t.ground_plane_deviation_mm);
}

TEST_CASE("angle errors wrap to -180..180 deg: a whole turn is no error, 181 deg is 179", "[report]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 3);
  StateFile track = gt;
  track.frames[1] = frame_at(m, 1, deg(10.0 + 360.0 * 3), 0.001);  // three turns ahead
  track.frames[2] = frame_at(m, 2, deg(20.0 + 181.0), 0.002);       // -179 after wrapping
  const TrackFigures t = evaluate_track(m, track, &gt, std::nullopt);
  REQUIRE(t.joint_angle_error_deg);
  CHECK(t.joint_angle_error_deg->max == Approx(179.0));
  CHECK(t.series.joint_error[1][0] == Approx(0.0).margin(1e-9));
  CHECK(t.series.joint_error[2][0] == Approx(-179.0));
}

TEST_CASE("lost frames stay in the statistics and are counted (frame 0 not)", "[report]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 4);
  StateFile track = gt;
  track.frames[0].extras.set("lost", true);
  track.frames[2] = frame_at(m, 2, deg(20.0 + 4.0), 0.002);
  track.frames[2].extras.set("lost", true);
  track.frames[3].extras.set("lost", false);
  const TrackFigures t = evaluate_track(m, track, &gt, std::nullopt);
  CHECK(t.lost_frames == 1);
  CHECK(t.recovered == 2);  // frame 1 after the lost frame 0, frame 3 after the lost frame 2
  CHECK(t.joint_angle_error_deg->max == Approx(4.0));  // the lost frame's error is in
  // Frame 2 is 4 deg off (neither off by > 5 nor within 2): the flag's
  // honesty counts frames 1 and 3, exact and not flagged.
  REQUIRE(t.loss_detection);
  CHECK(t.loss_detection->off_frames == 0);
  CHECK(t.loss_detection->good_frames == 2);
  CHECK(t.loss_detection->good_flagged == 0);

  // A frame 8 deg off and not flagged, one 1 deg off and flagged.
  track.frames[1] = frame_at(m, 1, deg(10.0 + 8.0), 0.002);
  track.frames[3] = frame_at(m, 3, deg(30.0 + 1.0), 0.002);
  track.frames[3].extras.set("lost", true);
  const TrackFigures u = evaluate_track(m, track, &gt, std::nullopt);
  REQUIRE(u.loss_detection);
  CHECK(u.loss_detection->off_frames == 1);
  CHECK(u.loss_detection->off_flagged == 0);
  CHECK(u.loss_detection->good_frames == 1);
  CHECK(u.loss_detection->good_flagged == 1);
  Report report;
  report.track = u;
  const nlohmann::ordered_json j = report_to_json(report);
  CHECK(j["lost_flag"]["off_5deg_frames"] == 1);
  CHECK(j["lost_flag"]["within_2deg_flagged"] == 1);
  CHECK(u.recovered == 1);  // frame 1 after the lost frame 0; frames 2 and 3 stay lost
  CHECK(j["recovered"] == 1);
}

TEST_CASE("constraint deviation is recomputed from the state, not read from the file", "[report]") {
  const Mechanism m = test_mechanism();
  StateFile track = make_state_file(m);
  // Arm at 0, 30, 90 deg: the point (0.1, 0, 0) is 0, 50, 100 mm off the x axis.
  track.frames.push_back(frame_at(m, 0, deg(45.0), 0.0));
  track.frames.push_back(frame_at(m, 1, deg(30.0), 0.0));
  track.frames.push_back(frame_at(m, 2, deg(90.0), 0.0));
  track.frames.push_back(frame_at(m, 3, 0.0, 0.0));
  for (StateFrame& f : track.frames) f.constraint_deviation_m = 123.0;  // lies
  const TrackFigures t = evaluate_track(m, track, nullptr, std::nullopt);
  CHECK(t.constraint_deviation_mm.max == Approx(100.0));
  CHECK(t.constraint_deviation_mm.mean == Approx((50.0 + 100.0 + 0.0) / 3.0));
}

TEST_CASE("ground-plane deviation is the base error along the normal", "[report]") {
  const Mechanism m = test_mechanism();
  StateFile gt = make_state_file(m);
  StateFile track = make_state_file(m);
  for (int i = 0; i < 4; ++i) gt.frames.push_back(frame_at(m, i, 0.0, 0.0, Vec3(0.01 * i, 0, 0.15)));
  // Errors: x +5 mm (in the plane), z -2, +4, -6 mm.
  const double dz_mm[] = {0, -2, 4, -6};
  for (int i = 0; i < 4; ++i) track.frames.push_back(frame_at(m, i, 0.0, 0.0, Vec3(0.01 * i + 0.005, 0, 0.15 + dz_mm[i] / 1000.0)));
  GroundPlane plane;
  plane.normal_world = Vec3::UnitZ();
  plane.point_world = Vec3(0, 0, 0.15);
  const TrackFigures t = evaluate_track(m, track, &gt, plane);
  REQUIRE(t.ground_plane_deviation_mm);
  CHECK(t.ground_plane_deviation_mm->mean == Approx(4.0));
  CHECK(t.ground_plane_deviation_mm->max == Approx(6.0));
  CHECK(t.ground_plane_deviation_mm->rms == Approx(std::sqrt((4 + 16 + 36) / 3.0)));
  CHECK(t.base_translation_axis_rms_mm[0] == Approx(5.0));
  CHECK(t.base_translation_axis_rms_mm[1] == Approx(0.0).margin(1e-12));
  CHECK(t.base_translation_axis_rms_mm[2] == Approx(std::sqrt((4 + 16 + 36) / 3.0)));
}

TEST_CASE("without ground truth only what needs no truth is reported", "[report]") {
  const Mechanism m = test_mechanism();
  StateFile track = make_gt(m, 4);
  for (int i = 0; i < 4; ++i) {
    track.frames[i].extras.set("time_ms", 10.0 * (i + 1));
    track.frames[i].extras.set("silhouette_iou", std::vector<double>{0.9, 0.8});
    track.frames[i].extras.set("confidence", 0.9 - 0.1 * i);
    track.frames[i].extras.set("residual_px", 0.5 * i);
    track.frames[i].extras.set("correspondences", std::vector<double>{100, 50});
    track.frames[i].extras.set("soft_hard_deg", 0.001 * i);
  }
  const TrackFigures t = evaluate_track(m, track, nullptr, std::nullopt);
  CHECK_FALSE(t.has_ground_truth);
  CHECK_FALSE(t.joint_angle_error_deg);
  CHECK_FALSE(t.joint_offset_error_mm);
  CHECK_FALSE(t.base_rotation_error_deg);
  CHECK_FALSE(t.base_translation_error_mm);
  REQUIRE(t.timing_ms);
  CHECK(t.timing_ms->median == Approx(30.0));  // frames 1..3: 20, 30, 40
  REQUIRE(t.silhouette_iou);
  CHECK(t.silhouette_iou->min == Approx(0.8));
  REQUIRE(t.confidence);
  CHECK(t.confidence->min == Approx(0.6));  // frames 1..3: 0.8, 0.7, 0.6
  REQUIRE(t.correspondences);
  CHECK(t.correspondences->mean == Approx(150.0));
  REQUIRE(t.soft_hard_max_deg);
  CHECK(*t.soft_hard_max_deg == Approx(0.003));
  Report r;
  r.track = t;
  const auto j = report_to_json(r);
  CHECK(j["format"] == "lctrack-report/1");
  CHECK_FALSE(j.contains("joint_angle_error_deg"));
  CHECK(j.contains("constraint_deviation_mm"));
  CHECK(j.contains("timing_ms"));
  CHECK(j["soft_hard_deg"]["max"].get<double>() == Approx(0.003));
}

TEST_CASE("mismatched names or frame counts are input errors naming the file and field", "[report]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 4);
  StateFile shorter = gt;
  shorter.frames.pop_back();
  try {
    check_same_frames(shorter, "track.json", gt, "gt.json");
    FAIL("expected InputError");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("track.json") && Catch::Contains("'frames'") && Catch::Contains("gt.json"));
  }
  StateFile renamed = gt;
  renamed.joints[0] = "crank";
  CHECK_THROWS_WITH(check_state_matches(m, renamed, "t.json"), Catch::Contains("t.json") && Catch::Contains("'joints'"));
  CHECK_THROWS_AS(check_same_frames(renamed, "t.json", gt, "gt.json"), InputError);
  StateFile other = gt;
  other.mechanism = "piston";
  CHECK_THROWS_WITH(check_same_frames(other, "t.json", gt, "gt.json"), Catch::Contains("'mechanism'"));
  StateFile reindexed = gt;
  reindexed.frames[2].index = 7;
  CHECK_THROWS_WITH(check_same_frames(reindexed, "t.json", gt, "gt.json"), Catch::Contains("frames[2].index"));
}

TEST_CASE("gates: each threshold is one check, a wrong track misses, unmeasured figures miss", "[report][gate]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 6);
  StateFile wrong = gt;
  for (int i = 1; i < 6; ++i) wrong.frames[i] = frame_at(m, i, deg(10.0 * i + 10.0), 0.001 * i);  // 10° off
  GateThresholds g;
  g.joint_angle_rms_deg = 1.0;
  g.joint_angle_max_deg = 3.0;
  g.soft_hard_max_deg = 0.01;
  g.off_soft_ratio_min = 10.0;
  g.max_lost_frames = 0;
  Report r;
  r.track = evaluate_track(m, wrong, &gt, std::nullopt);
  const std::vector<GateCheck> checks = check_gates(r, g);
  REQUIRE(checks.size() == 5);
  CHECK_FALSE(checks[0].pass);
  CHECK(*checks[0].value == Approx(10.0));
  CHECK_FALSE(checks[1].pass);
  CHECK_FALSE(checks[2].pass);  // no soft_hard_deg in the track
  CHECK_FALSE(checks[2].value);
  CHECK_FALSE(checks[3].pass);  // no --compare
  CHECK_THAT(checks[3].missing_why, Catch::Contains("--compare"));
  CHECK(checks[4].pass);

  Report good;
  good.track = evaluate_track(m, gt, &gt, std::nullopt);
  StateFile off = gt;
  for (int i = 1; i < 6; ++i) off.frames[i] = frame_at(m, i, deg(10.0 * i), 0.001 * i);
  good.compare = evaluate_track(m, off, &gt, std::nullopt);
  good.off_soft_ratio = deviation_ratio(good.track, *good.compare);
  GateThresholds angles;
  angles.joint_angle_rms_deg = 1.0;
  angles.joint_angle_max_deg = 3.0;
  for (const GateCheck& c : check_gates(good, angles)) CHECK(c.pass);
  good.gated = true;
  good.gates = check_gates(good, angles);
  const auto j = report_to_json(good);
  CHECK(j["gate"]["pass"] == true);
  CHECK(j.contains("compare"));
  CHECK(report_summary(good).find("PASS joint_angle_error_deg.rms") != std::string::npos);
}

TEST_CASE("gates on the lost flag's honesty: fractions of the off frames flagged and of the good frames flagged",
          "[report][gate]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 6);
  StateFile track = gt;
  // Frames 1-3 are 10 deg off; 1 and 2 are flagged. Frames 4-5 are exact; 5 is flagged.
  for (int i = 1; i <= 3; ++i) track.frames[i] = frame_at(m, i, deg(10.0 * i + 10.0), 0.002);
  track.frames[1].extras.set("lost", true);
  track.frames[2].extras.set("lost", true);
  track.frames[5].extras.set("lost", true);
  GateThresholds g;
  g.lost_flag_recall_min = 0.9;
  g.lost_flag_false_alarm_max = 0.5;
  Report r;
  r.track = evaluate_track(m, track, &gt, std::nullopt);
  const std::vector<GateCheck> checks = check_gates(r, g);
  REQUIRE(checks.size() == 2);
  CHECK(*checks[0].value == Approx(2.0 / 3.0));
  CHECK_FALSE(checks[0].pass);  // 2 of 3 < 0.9
  CHECK(*checks[1].value == Approx(0.5));
  CHECK(checks[1].pass);        // 1 of 2 <= 0.5
  // Without any frame off by > 5 deg the recall is not measured: a miss.
  Report exact;
  exact.track = evaluate_track(m, gt, &gt, std::nullopt);
  const std::vector<GateCheck> none = check_gates(exact, g);
  CHECK_FALSE(none[0].pass);
  CHECK_THAT(none[0].missing_why, Catch::Contains("no frame is off"));
}

TEST_CASE("leave-and-return gates: the angles of the frames not lost, and how many frames were recovered",
          "[report][gate]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 8);
  StateFile track = gt;
  // Frames 2-4 are 40 deg off and flagged lost, frame 5 is the first after
  // them (recovered) and 1 deg off, the others exact.
  for (int i = 2; i <= 4; ++i) {
    track.frames[i] = frame_at(m, i, deg(10.0 * i + 40.0), 0.002 * i);
    track.frames[i].extras.set("lost", true);
  }
  track.frames[5] = frame_at(m, 5, deg(10.0 * 5 + 1.0), 0.002 * 5);
  Report r;
  r.track = evaluate_track(m, track, &gt, std::nullopt);
  REQUIRE(r.track.tracked_joint_angle_error_deg);
  // 4 frames not lost (1, 5, 6, 7) x the revolute joints: one error of 1 deg.
  int revolute = 0;
  for (const Joint& j : m.joints) revolute += j.type == JointType::kRevolute ? 1 : 0;
  REQUIRE(revolute > 0);
  CHECK(r.track.tracked_joint_angle_error_deg->max == Approx(1.0));
  CHECK(r.track.tracked_joint_angle_error_deg->rms == Approx(std::sqrt(1.0 / (4.0 * revolute))));
  CHECK(r.track.joint_angle_error_deg->max == Approx(40.0));
  CHECK(r.track.recovered == 1);
  GateThresholds g;
  g.tracked_joint_angle_rms_deg = 0.6;
  g.min_recovered = 1;
  std::vector<GateCheck> checks = check_gates(r, g);
  REQUIRE(checks.size() == 2);
  CHECK(checks[0].figure == "tracked_joint_angle_error_deg.rms");
  CHECK(checks[0].pass);
  CHECK(checks[1].figure == "recovered");
  CHECK(checks[1].pass);
  g.min_recovered = 2;
  g.tracked_joint_angle_rms_deg = 0.1;
  checks = check_gates(r, g);
  CHECK_FALSE(checks[0].pass);
  CHECK_FALSE(checks[1].pass);
  const auto j = report_to_json(r);
  CHECK(j["tracked_joint_angle_error_deg"]["max"].get<double>() == Approx(1.0));
  // Every evaluated frame lost: nothing to measure, a miss that says why.
  StateFile all_lost = gt;
  for (int i = 1; i < 8; ++i) all_lost.frames[i].extras.set("lost", true);
  Report none;
  none.track = evaluate_track(m, all_lost, &gt, std::nullopt);
  CHECK_FALSE(none.track.tracked_joint_angle_error_deg);
  checks = check_gates(none, g);
  CHECK_FALSE(checks[0].pass);
  CHECK_THAT(checks[0].missing_why, Catch::Contains("every evaluated frame is lost"));
}

TEST_CASE("off / soft ratio of the mean constraint deviations", "[report]") {
  TrackFigures soft, off;
  soft.evaluated_frames = off.evaluated_frames = 3;
  soft.constraint_deviation_mm.mean = 0.002;
  off.constraint_deviation_mm.mean = 0.5;
  CHECK(*deviation_ratio(soft, off) == Approx(250.0));
  soft.constraint_deviation_mm.mean = 0.0;
  CHECK(std::isinf(*deviation_ratio(soft, off)));
  soft.evaluated_frames = 0;
  CHECK_FALSE(deviation_ratio(soft, off));
}

TEST_CASE("load_eval_inputs reads a sequence directory and rejects a track of another length", "[report]") {
  const std::filesystem::path dir = scratch("inputs");
  const Scenario sc = load_scenario(std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios/piston/scenario.json");
  save_scenario(sc, dir / "scenario.json");
  StateFile gt = make_state_file(sc.mechanism);
  for (int i = 0; i < 4; ++i) {
    State s;
    s.T_world_base = SE3::Identity();
    s.theta = VecX::Zero(sc.mechanism.num_joints());
    s.theta[0] = deg(5.0 * i);
    gt.frames.push_back(make_state_frame(sc.mechanism, s, i));
  }
  write_state_file(gt, dir / "gt.json");
  write_state_file(gt, dir / "track.json");
  EvalOptions o;
  o.sequence = dir;
  o.track = dir / "track.json";
  const EvalInputs in = load_eval_inputs(o);
  CHECK(in.has_scenario);
  REQUIRE(in.gt);
  const Report r = make_report(in);
  CHECK(r.track.joint_angle_error_deg->max == Approx(0.0).margin(1e-12));
  write_report(r, dir / "report.json");
  CHECK(std::filesystem::exists(dir / "report.json"));

  StateFile shorter = gt;
  shorter.frames.pop_back();
  write_state_file(shorter, dir / "short.json");
  o.track = dir / "short.json";
  CHECK_THROWS_WITH(load_eval_inputs(o), Catch::Contains("short.json") && Catch::Contains("'frames'"));
  o.track = dir / "track.json";
  o.compare = dir / "short.json";
  CHECK_THROWS_AS(load_eval_inputs(o), InputError);
  std::filesystem::remove_all(dir);
}

TEST_CASE("ground-truth motion: the largest shift of a tracked link's vertex between frames, as cv::projectPoints gives it",
          "[report][motion]") {
  const Mechanism m = test_mechanism();
  const Scenario sc = one_camera_scenario(m);
  const CameraSpec& cam = sc.cameras[0];
  const StateFile gt = make_gt(m, 4);

  const std::vector<double> motion = ground_truth_motion_px(sc, gt);
  REQUIRE(motion.size() == 3);  // frames 1..3
  cv::Mat rvec, tvec;
  cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F);
  for (int r = 0; r < 3; ++r) {
    t.at<double>(r) = cam.camera.T_cam_world.translation()[r];
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = cam.camera.T_cam_world.linear()(r, c);
  }
  cv::Rodrigues(R, rvec);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 600, 0, 320, 0, 600, 240, 0, 0, 1);
  for (int f = 1; f < 4; ++f) {
    double expected = 0.0;
    for (int link = 1; link <= 2; ++link) {
      for (const Eigen::Vector3f& v : sc.link_meshes[link].positions) {
        std::vector<cv::Point3d> world;
        for (int g : {f - 1, f}) {
          const Vec3 p = gt.frames[g].T_world_link[link] * v.cast<double>();
          world.emplace_back(p.x(), p.y(), p.z());
        }
        std::vector<cv::Point2d> px;
        cv::projectPoints(world, rvec, t, K, cv::noArray(), px);
        expected = std::max(expected, std::hypot(px[1].x - px[0].x, px[1].y - px[0].y));
      }
    }
    INFO("frame " << f);
    CHECK(motion[f - 1] == Approx(expected).epsilon(1e-9));
    CHECK(motion[f - 1] > 10.0);  // ~600 / 0.5 * 0.1 * 2 sin 5 deg = 21 px at the tip
  }
}

TEST_CASE("out of view: a frame whose tracked links project into no camera's image counts as off for the lost flag",
          "[report][lost]") {
  const Mechanism m = test_mechanism();
  Scenario sc = one_camera_scenario(m);
  StateFile gt = make_gt(m, 5);
  // Frame 2: the whole chain 2 m to the side (u ~ 320 + 600 * 2 / 0.5);
  // frame 3: 1 m back, behind the camera (which looks along +z from z = -0.5).
  gt.frames[2] = frame_at(m, 2, deg(20.0), 0.002, Vec3(2.0, 0.0, 0.0));
  gt.frames[3] = frame_at(m, 3, deg(30.0), 0.003, Vec3(0.0, 0.0, -1.0));
  CHECK(sc.cameras[0].camera.to_camera(gt.frames[3].T_world_link[1] * Vec3(0.1, 0, 0)).z() < 0.0);
  const std::vector<bool> in_view = ground_truth_in_view(sc, gt);
  CHECK(in_view == std::vector<bool>{true, true, false, false, true});
  // The static base's vertex does not count, wherever it is: at the origin
  // it is in view in every frame, and frame 2 stays out of view.
  sc.link_meshes[0].positions = {Eigen::Vector3f(0.0f, 0.0f, 0.0f)};
  CHECK(ground_truth_in_view(sc, gt) == in_view);

  // A track that holds the last seen state while the truth is away: its
  // angles happen to be exact, and it says lost on frames 2 and 3; frame 4
  // is back and not flagged.
  StateFile track = gt;
  track.frames[2] = frame_at(m, 2, deg(20.0), 0.002);
  track.frames[2].extras.set("lost", true);
  track.frames[3] = frame_at(m, 3, deg(30.0), 0.003);
  track.frames[3].extras.set("lost", true);
  // Without the view, frames 2 and 3 are off by the base alone (1-2 m).
  const TrackFigures blind = evaluate_track(m, track, &gt, std::nullopt);
  REQUIRE(blind.loss_detection);
  CHECK(blind.loss_detection->good_frames == 2);
  CHECK(blind.loss_detection->good_flagged == 0);
  CHECK(blind.loss_detection->out_of_view_frames == 0);
  CHECK(blind.loss_detection->base_off_frames == 2);
  CHECK(blind.loss_detection->base_off_flagged == 2);
  const TrackFigures t = evaluate_track(m, track, &gt, std::nullopt, &in_view);
  REQUIRE(t.loss_detection);
  CHECK(t.loss_detection->good_frames == 2);
  CHECK(t.loss_detection->good_flagged == 0);
  CHECK(t.loss_detection->off_frames == 2);
  CHECK(t.loss_detection->off_flagged == 2);
  CHECK(t.loss_detection->out_of_view_frames == 2);
  CHECK(t.loss_detection->out_of_view_flagged == 2);
  CHECK(t.loss_detection->base_off_frames == 0);  // out of view is said first
  // Not flagging an unseen frame is a miss, however close its angles.
  track.frames[3].extras.set("lost", false);
  const TrackFigures u = evaluate_track(m, track, &gt, std::nullopt, &in_view);
  CHECK(u.loss_detection->off_frames == 2);
  CHECK(u.loss_detection->off_flagged == 1);
  CHECK(u.loss_detection->out_of_view_flagged == 1);
  Report report;
  report.track = u;
  const nlohmann::ordered_json j = report_to_json(report);
  CHECK(j["lost_flag"]["out_of_view_frames"] == 2);
  CHECK(j["lost_flag"]["out_of_view_flagged"] == 1);
  CHECK_THAT(report_summary(report), Catch::Contains("includes 2 frames out of view, 1 flagged"));
}

TEST_CASE("base off: with a base the track never moved, a frame > 10 mm or 5 deg off counts as off, whatever its joints",
          "[report][lost]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 6);
  const Vec3 off(0.015, 0.0, 0.0);
  // A fixed base 15 mm off (the same pose in every frame), exact joints but
  // frame 4's, 8 deg off. Flagged: frames 1, 3 and 4. Frame 3 is out of
  // view: said as such, not as off by the base.
  StateFile track = gt;
  for (int f = 0; f < 6; ++f) {
    track.frames[f] = frame_at(m, f, deg(10.0 * f + (f == 4 ? 8.0 : 0.0)), 0.001 * f, off);
    track.frames[f].extras.set("lost", f == 1 || f == 3 || f == 4);
  }
  const std::vector<bool> in_view = {true, true, true, false, true, true};
  const TrackFigures t = evaluate_track(m, track, &gt, std::nullopt, &in_view);
  REQUIRE(t.loss_detection);
  const TrackFigures::LossDetection& d = *t.loss_detection;
  CHECK(d.off_frames == 5);
  CHECK(d.off_flagged == 3);
  CHECK(d.out_of_view_frames == 1);
  CHECK(d.out_of_view_flagged == 1);
  CHECK(d.base_off_frames == 3);  // frames 1, 2 and 5 (frame 4 is off by its joint)
  CHECK(d.base_off_flagged == 1);
  CHECK(d.good_frames == 0);
  Report report;
  report.track = t;
  const nlohmann::ordered_json j = report_to_json(report);
  CHECK(j["lost_flag"]["base_off_frames"] == 3);
  CHECK(j["lost_flag"]["base_off_flagged"] == 1);
  CHECK_THAT(report_summary(report),
             Catch::Contains("3 of 5 frames off by > 5 deg flagged, 0 of 0 within 2 deg flagged (the first count includes "
                             "1 frames out of view, 1 flagged; 3 frames off by the base alone (> 10 mm or 5 deg), 1 "
                             "flagged)"));

  // A free base (it moves from frame to frame) as far off, or turned 6 deg,
  // with exact joints: its error is an accuracy figure, and the frames are
  // within 2 deg (frame 1's flag a false alarm).
  StateFile free = gt;
  free.frames[1] = frame_at(m, 1, deg(10.0), 0.001, off);
  free.frames[1].extras.set("lost", true);
  State turned;
  turned.T_world_base = SE3::Identity();
  turned.T_world_base.linear() = Eigen::AngleAxisd(deg(6.0), Vec3::UnitZ()).toRotationMatrix();
  turned.theta = VecX(2);
  turned.theta << deg(20.0), 0.002;
  free.frames[2] = make_state_frame(m, turned, 2);
  const TrackFigures u = evaluate_track(m, free, &gt, std::nullopt);
  REQUIRE(u.loss_detection);
  CHECK(u.loss_detection->base_off_frames == 0);
  CHECK(u.loss_detection->off_frames == 0);
  CHECK(u.loss_detection->good_frames == 5);
  CHECK(u.loss_detection->good_flagged == 1);
  REQUIRE(u.base_translation_error_mm);
  CHECK(u.base_translation_error_mm->max == Approx(15.0));
}

TEST_CASE("gates on the base: a base 4 mm and 2 deg off misses tighter thresholds and passes looser ones", "[report][gate]") {
  const Mechanism m = test_mechanism();
  const StateFile gt = make_gt(m, 5);
  StateFile track = gt;
  for (int i = 1; i < 5; ++i) {
    track.frames[i] = frame_at(m, i, deg(10.0 * i), 0.001 * i, Vec3(0.004, 0.0, 0.0));
    track.frames[i].T_world_base.linear() = Eigen::AngleAxisd(deg(2.0), Vec3::UnitZ()).toRotationMatrix();
  }
  Report r;
  r.track = evaluate_track(m, track, &gt, std::nullopt);
  GateThresholds tight;
  tight.base_translation_rms_mm = 3.0;
  tight.base_rotation_rms_deg = 1.0;
  const std::vector<GateCheck> miss = check_gates(r, tight);
  REQUIRE(miss.size() == 2);
  CHECK(miss[0].figure == "base_translation_error_mm.rms");
  CHECK(miss[0].threshold == "base_translation_rms_mm");
  CHECK(*miss[0].value == Approx(4.0));
  CHECK_FALSE(miss[0].pass);
  CHECK(miss[1].figure == "base_rotation_error_deg.rms");
  CHECK(*miss[1].value == Approx(2.0));
  CHECK_FALSE(miss[1].pass);
  GateThresholds loose;
  loose.base_translation_rms_mm = 5.0;
  loose.base_rotation_rms_deg = 3.0;
  for (const GateCheck& c : check_gates(r, loose)) CHECK(c.pass);
  // Without gt.json the base is not measured: a miss that says why.
  Report no_gt;
  no_gt.track = evaluate_track(m, track, nullptr, std::nullopt);
  const std::vector<GateCheck> unmeasured = check_gates(no_gt, loose);
  REQUIRE(unmeasured.size() == 2);
  CHECK_FALSE(unmeasured[0].pass);
  CHECK_THAT(unmeasured[0].missing_why, Catch::Contains("gt.json"));
}
