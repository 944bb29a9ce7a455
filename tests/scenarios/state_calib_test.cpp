#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "scenarios/calib_io.hpp"
#include "scenarios/ground_truth.hpp"
#include "scenarios/state_io.hpp"
#include "test_util.hpp"

using namespace lct;

TEST_CASE("state files round-trip exactly, extras included", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("pantograph"));
  StateFile f = make_state_file(s.mechanism);
  for (int k = 0; k < 5; ++k) {
    StateFrame fr = make_state_frame(s.mechanism, ground_truth_state(s, k * 10), k * 10);
    fr.extras.set("time_ms", 12.5 + k);
    fr.extras.set("iterations", 4.0);
    fr.extras.set("correspondences", std::vector<double>{310, 295});
    fr.extras.set("silhouette_iou", std::vector<double>{0.93, std::nan("")});
    fr.extras.set("residual_px", std::nan(""));
    fr.extras.set("lost", k == 3);
    f.frames.push_back(fr);
  }
  const auto dir = test::scratch("state");
  write_state_file(f, dir / "track.json");
  const StateFile r = read_state_file(dir / "track.json");
  CHECK(r.mechanism == "pantograph");
  CHECK(r.joints == f.joints);
  CHECK(r.links == f.links);
  REQUIRE(r.frames.size() == 5);
  for (std::size_t i = 0; i < 5; ++i) {
    CHECK(r.frames[i].index == f.frames[i].index);
    CHECK(r.frames[i].joints == f.frames[i].joints);
    CHECK(r.frames[i].T_world_base.matrix() == f.frames[i].T_world_base.matrix());
    for (std::size_t k = 0; k < r.links.size(); ++k) CHECK(r.frames[i].T_world_link[k].matrix() == f.frames[i].T_world_link[k].matrix());
    CHECK(r.frames[i].constraint_deviation_m == f.frames[i].constraint_deviation_m);
    CHECK(r.frames[i].extras.number("time_ms") == f.frames[i].extras.number("time_ms"));
    CHECK(r.frames[i].extras.number("iterations").value() == 4.0);
    CHECK(r.frames[i].extras.array("correspondences").value() == std::vector<double>{310, 295});
    CHECK(std::isnan(r.frames[i].extras.array("silhouette_iou").value()[1]));
    CHECK(std::isnan(r.frames[i].extras.number("residual_px").value()));
    CHECK(r.frames[i].extras.flag("lost").value() == (i == 3));
    CHECK(f.frames[i].constraint_deviation_m < 1e-9);
  }
  // The base pose and T_world_link agree with forward kinematics.
  CHECK(r.frames[0].T_world_link[0].isApprox(r.frames[0].T_world_base, 1e-15));
}

TEST_CASE("bad state files name the file and the field", "[scenarios]") {
  const auto dir = test::scratch("state_bad");
  const std::string head = R"({"format": "lctrack-state/1", "mechanism": "m", "joints": ["j"], "links": ["base", "arm"], "frames": [)";
  const std::string I = "[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]";
  const auto error = [&](const std::string& frames) {
    test::write_file(dir / "s.json", head + frames + "]}");
    try {
      read_state_file(dir / "s.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string ok = R"({"index": 0, "T_world_base": )" + I + R"(, "joints": [0.5], "T_world_link": {"base": )" + I +
                         R"(, "arm": )" + I + R"(}, "constraint_deviation_m": 0})";
  CHECK(error(ok) == "(no error)");
  CHECK_THAT(error(R"({"index": 0, "T_world_base": [1, 2], "joints": [0.5]})"),
             Catch::Contains("s.json: frames[0].T_world_base: expected 16 numbers, got 2"));
  CHECK_THAT(error(R"({"index": 0, "T_world_base": )" + I + R"(, "joints": [0.5, 1]})"),
             Catch::Contains("s.json: frames[0].joints: expected 1 numbers, got 2"));
  CHECK_THAT(error(R"({"index": 0, "T_world_base": )" + I + R"(, "joints": [0.5], "T_world_link": {"base": )" + I + "}}"),
             Catch::Contains("s.json: frames[0].T_world_link.arm: missing required field"));
  CHECK_THAT(error(R"({"index": 0, "T_world_base": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "joints": [0.5]})"),
             Catch::Contains("frames[0].T_world_base: expected a rigid motion"));
  CHECK_THAT(error(R"({"index": 0, "T_world_base": )" + I + R"(, "joints": [null]})"),
             Catch::Contains("frames[0].joints[0]: expected a number, got null"));
}

TEST_CASE("calib.yaml round trip: cv::FileStorage reads it, R and T agree with the two camera poses", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("piston"));
  Calibration c = calibration_from_scenario(s);
  c.cameras[1].D = {0.01, -0.02, 0.001, 0.002, 0.003, 0, 0, 0};  // 8 coefficients (rational model)
  const auto dir = test::scratch("calib");
  write_calib_yaml(c, dir / "calib.yaml");

  cv::FileStorage fs((dir / "calib.yaml").string(), cv::FileStorage::READ);
  REQUIRE(fs.isOpened());
  CHECK(static_cast<int>(fs["num_cameras"]) == 2);
  CHECK(static_cast<int>(fs["image_width"]) == 640);
  CHECK(static_cast<int>(fs["image_height"]) == 480);
  cv::Mat K0, D0, T0, T1, R, T;
  fs["K_0"] >> K0;
  fs["D_0"] >> D0;
  fs["T_cam_world_0"] >> T0;
  fs["T_cam_world_1"] >> T1;
  fs["R"] >> R;
  fs["T"] >> T;
  CHECK(K0.at<double>(0, 0) == 600.0);
  CHECK(D0.rows == 1);
  CHECK(D0.cols == 5);
  // x_cam1 = R x_cam0 + T for any world point.
  const cv::Mat X = (cv::Mat_<double>(4, 1) << 0.03, -0.02, 0.1, 1.0);
  const cv::Mat x0 = T0 * X, x1 = T1 * X;
  const cv::Mat x1_from_0 = R * x0.rowRange(0, 3) + T;
  CHECK(cv::norm(x1_from_0 - x1.rowRange(0, 3)) < 1e-12);
  // The stereo baseline of the piston rig is 0.1 m.
  CHECK(cv::norm(T) == Approx(0.1).epsilon(1e-9));

  const Calibration r = read_calib_yaml(dir / "calib.yaml");
  REQUIRE(r.cameras.size() == 2);
  for (int i = 0; i < 2; ++i) {
    CHECK(r.cameras[static_cast<std::size_t>(i)].K == c.cameras[static_cast<std::size_t>(i)].K);
    CHECK(r.cameras[static_cast<std::size_t>(i)].T_cam_world.matrix() == c.cameras[static_cast<std::size_t>(i)].T_cam_world.matrix());
  }
  CHECK(r.cameras[1].D == c.cameras[1].D);
  CHECK(r.pinhole(0).project(Vec3(0, 0, 0.1)).isApprox(s.cameras[0].camera.project(Vec3(0, 0, 0.1))));
}

/// read_calib_yaml's message for a calib.yaml of `text` (after the YAML
/// header) written into `dir`, or "(no error)".
static std::string calib_error(const std::filesystem::path& dir, const std::string& text) {
  test::write_file(dir / "calib.yaml", "%YAML:1.0\n---\n" + text);
  try {
    read_calib_yaml(dir / "calib.yaml");
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
  return std::string("(no error)");
}

TEST_CASE("bad calib.yaml files name the key", "[scenarios]") {
  const auto dir = test::scratch("calib_bad");
  const auto error = [&](const std::string& text) { return calib_error(dir, text); };
  const std::string K = "K_0: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n";
  const std::string T = "T_cam_world_0: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [ 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1. ]\n";
  const std::string head = "num_cameras: 1\nimage_width: 640\nimage_height: 480\n";
  const auto D = [](int n) {
    std::string d = "D_0: !!opencv-matrix\n   rows: 1\n   cols: " + std::to_string(n) + "\n   dt: d\n   data: [";
    for (int i = 0; i < n; ++i) d += std::string(i ? ", " : " ") + "0.";
    return d + " ]\n";
  };
  for (int n : {4, 5, 8, 12, 14}) CHECK(error(head + K + D(n) + T) == "(no error)");
  // A key of the user's own with '-' inside, as cv::FileStorage allows: read past.
  CHECK(error(head + "rig-name: \"left-right\"\n" + K + D(5) + T) == "(no error)");
  CHECK_THAT(error(head + "-rig: 1\n" + K + D(5) + T), Catch::Contains("calib.yaml: (root): expected a mapping of keys, got a sequence"));
  CHECK_THAT(error(head + K + D(6) + T), Catch::Contains("calib.yaml: D_0: expected a 1xN or Nx1 vector with N = 4, 5, 8, 12 or 14"));
  CHECK_THAT(error(head + D(5) + T), Catch::Contains("calib.yaml: K_0: missing (expected a 3x3 matrix)"));
  CHECK_THAT(error("num_cameras: 1\nimage_width: 640\n" + K + D(5) + T), Catch::Contains("calib.yaml: image_height: missing or not an integer"));
  std::string bad_T = T;
  bad_T.replace(bad_T.find("[ 1."), 4, "[ 3.");
  CHECK_THAT(error(head + K + D(5) + bad_T), Catch::Contains("calib.yaml: T_cam_world_0: expected a rotation"));
  CHECK_THAT(error("num_cameras: [ unclosed\n"), Catch::Contains("calib.yaml"));
}

TEST_CASE("calib.yaml depth: a registered and an unregistered depth camera round trip under the contract's keys", "[scenarios]") {
  Scenario s = load_scenario(test::scenario_path("piston"));
  s.cameras[0].depth.enabled = true;
  s.cameras[0].depth.scale_mm = 0.25;
  Calibration c = calibration_from_scenario(s);
  REQUIRE(c.cameras[0].depth.has_value());
  CHECK(c.cameras[0].depth->registered);
  CHECK(c.cameras[0].depth->scale_mm == 0.25);
  CHECK_FALSE(c.cameras[1].depth.has_value());  // depth is per camera

  const auto dir = test::scratch("calib_depth");
  write_calib_yaml(c, dir / "registered.yaml");
  {
    cv::FileStorage fs((dir / "registered.yaml").string(), cv::FileStorage::READ);
    REQUIRE(fs.isOpened());
    CHECK(fs["depth_scale_mm_0"].isReal());
    CHECK(static_cast<double>(fs["depth_scale_mm_0"]) == 0.25);
    for (const char* key : {"depth_K_0", "depth_D_0", "depth_T_depth_cam_0", "depth_image_width_0", "depth_image_height_0",
                            "depth_scale_mm_1", "depth_K_1"})
      CHECK(fs[key].empty());
  }
  const Calibration r = read_calib_yaml(dir / "registered.yaml");
  REQUIRE(r.cameras[0].depth.has_value());
  CHECK(r.cameras[0].depth->registered);
  CHECK(r.cameras[0].depth->scale_mm == 0.25);
  CHECK_FALSE(r.cameras[1].depth.has_value());

  // Camera 1 gets a depth camera of its own: 4 cm beside it, 320x240, its own lens.
  DepthCalibration own;
  own.scale_mm = 1.0;
  own.registered = false;
  own.K << 290.5, 0.25, 159.5, 0, 291.5, 119.5, 0, 0, 1;
  own.D = {-0.1, 0.02, 0.001, -0.002, 0.0005};
  own.T_depth_cam.linear() = Eigen::AngleAxisd(0.02, Vec3(0.3, 1, 0.1).normalized()).toRotationMatrix();
  own.T_depth_cam.translation() = Vec3(-0.04, 0.001, 0.002);
  own.image_width = 320;
  own.image_height = 240;
  c.cameras[1].depth = own;
  write_calib_yaml(c, dir / "unregistered.yaml");
  {
    cv::FileStorage fs((dir / "unregistered.yaml").string(), cv::FileStorage::READ);
    cv::Mat K1, D1, T1;
    fs["depth_K_1"] >> K1;
    fs["depth_D_1"] >> D1;
    fs["depth_T_depth_cam_1"] >> T1;
    CHECK(K1.size() == cv::Size(3, 3));
    CHECK(D1.size() == cv::Size(5, 1));  // 1xN
    CHECK(T1.size() == cv::Size(4, 4));
    CHECK(static_cast<int>(fs["depth_image_width_1"]) == 320);
    CHECK(static_cast<int>(fs["depth_image_height_1"]) == 240);
  }
  const Calibration u = read_calib_yaml(dir / "unregistered.yaml");
  REQUIRE(u.cameras[1].depth.has_value());
  const DepthCalibration& back = *u.cameras[1].depth;
  CHECK_FALSE(back.registered);
  CHECK(back.scale_mm == 1.0);
  CHECK(back.K == own.K);
  CHECK(back.D == own.D);
  CHECK(back.T_depth_cam.matrix() == own.T_depth_cam.matrix());
  CHECK(back.image_width == 320);
  CHECK(back.image_height == 240);
  CHECK(u.cameras[0].depth->registered);

  // Without distortion the depth camera has no depth_D key, and reads back without one.
  c.cameras[1].depth->D.clear();
  write_calib_yaml(c, dir / "no_d.yaml");
  CHECK(cv::FileStorage((dir / "no_d.yaml").string(), cv::FileStorage::READ)["depth_D_1"].empty());
  CHECK(read_calib_yaml(dir / "no_d.yaml").cameras[1].depth->D.empty());

  // The writer refuses what the reader would.
  c.cameras[1].depth->scale_mm = 0.0;
  CHECK_THROWS_WITH(write_calib_yaml(c, dir / "bad.yaml"), Catch::Contains("camera 1") && Catch::Contains("depth scale"));
  CHECK_FALSE(std::filesystem::exists(dir / "bad.yaml"));
}

TEST_CASE("bad depth keys in calib.yaml name the file and the key", "[scenarios]") {
  const auto dir = test::scratch("calib_depth_bad");
  const auto error = [&](const std::string& text) { return calib_error(dir, text); };
  const auto matrix = [](const std::string& key, int rows, int cols, const std::string& data) {
    return key + ": !!opencv-matrix\n   rows: " + std::to_string(rows) + "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ " +
           data + " ]\n";
  };
  const std::string identity = "1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.";
  const std::string camera = "num_cameras: 1\nimage_width: 640\nimage_height: 480\n" +
                             matrix("K_0", 3, 3, "500., 0., 320., 0., 500., 240., 0., 0., 1.") +
                             matrix("D_0", 1, 5, "0., 0., 0., 0., 0.") + matrix("T_cam_world_0", 4, 4, identity);
  const std::string scale = "depth_scale_mm_0: 0.1\n";
  const std::string K = matrix("depth_K_0", 3, 3, "300., 0., 160., 0., 300., 120., 0., 0., 1.");
  const std::string T = matrix("depth_T_depth_cam_0", 4, 4, "1., 0., 0., -0.05, 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.");
  const std::string size = "depth_image_width_0: 320\ndepth_image_height_0: 240\n";
  const std::string unregistered = K + T + size;

  CHECK(error(camera + scale) == "(no error)");
  CHECK(error(camera + "depth_scale_mm_0: 1\n") == "(no error)");  // an integer is a number too
  CHECK(error(camera + scale + unregistered) == "(no error)");
  CHECK(error(camera + scale + unregistered + matrix("depth_D_0", 1, 4, "0.1, 0., 0., 0.")) == "(no error)");

  CHECK_THAT(error(camera + "depth_scale_mm_0: -1.\n"),
             Catch::Contains("calib.yaml: depth_scale_mm_0: expected millimetres per unit in (0, 100], got -1"));
  CHECK_THAT(error(camera + "depth_scale_mm_0: 0\n"), Catch::Contains("calib.yaml: depth_scale_mm_0: expected millimetres per unit in (0, 100], got 0"));
  CHECK_THAT(error(camera + "depth_scale_mm_0: 250.\n"), Catch::Contains("calib.yaml: depth_scale_mm_0: expected millimetres per unit in (0, 100], got 250"));
  CHECK_THAT(error(camera + "depth_scale_mm_0: .Nan\n"), Catch::Contains("calib.yaml: depth_scale_mm_0: expected millimetres per unit in (0, 100]"));
  CHECK_THAT(error(camera + "depth_scale_mm_0: tenth\n"), Catch::Contains("calib.yaml: depth_scale_mm_0: expected a number"));
  CHECK_THAT(error(camera + "depth_scale_mm_0: [ 0.1 ]\n"), Catch::Contains("calib.yaml: depth_scale_mm_0: expected a number"));

  CHECK_THAT(error(camera + K), Catch::Contains("calib.yaml: depth_K_0: given without depth_scale_mm_0"));
  CHECK_THAT(error(camera + matrix("depth_D_0", 1, 5, "0., 0., 0., 0., 0.")), Catch::Contains("calib.yaml: depth_D_0: given without depth_scale_mm_0"));
  CHECK_THAT(error(camera + scale + K), Catch::Contains("calib.yaml: depth_T_depth_cam_0: missing (depth_K_0 is given"));
  CHECK_THAT(error(camera + scale + K + T), Catch::Contains("calib.yaml: depth_image_width_0: missing (depth_K_0 is given"));
  CHECK_THAT(error(camera + scale + size), Catch::Contains("calib.yaml: depth_K_0: missing (depth_image_width_0 is given"));
  CHECK_THAT(error(camera + scale + matrix("depth_D_0", 1, 5, "0., 0., 0., 0., 0.")),
             Catch::Contains("calib.yaml: depth_D_0: given without depth_K_0, depth_T_depth_cam_0, depth_image_width_0 and depth_image_height_0"));
  CHECK_THAT(error(camera + scale + unregistered + matrix("depth_D_0", 1, 3, "0., 0., 0.")),
             Catch::Contains("calib.yaml: depth_D_0: expected a 1xN or Nx1 vector with N = 4, 5, 8, 12 or 14"));
  CHECK_THAT(error(camera + scale + matrix("depth_K_0", 3, 3, "0., 0., 160., 0., 300., 120., 0., 0., 1.") + T + size),
             Catch::Contains("calib.yaml: depth_K_0: expected a camera matrix"));
  CHECK_THAT(error(camera + scale + matrix("depth_K_0", 2, 3, "300., 0., 160., 0., 300., 120.") + T + size),
             Catch::Contains("calib.yaml: depth_K_0: expected 3x3, got 2x3"));
  CHECK_THAT(error(camera + scale + K + matrix("depth_T_depth_cam_0", 4, 4, "2., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.") + size),
             Catch::Contains("calib.yaml: depth_T_depth_cam_0: expected a rotation"));
  CHECK_THAT(error(camera + scale + K + matrix("depth_T_depth_cam_0", 4, 4, "1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 1., 1.") + size),
             Catch::Contains("calib.yaml: depth_T_depth_cam_0: expected the last row [0 0 0 1]"));
  CHECK_THAT(error(camera + scale + K + T + "depth_image_width_0: 5000\ndepth_image_height_0: 240\n"),
             Catch::Contains("calib.yaml: depth_image_width_0: expected 16..4096 pixels, got 5000"));
  CHECK_THAT(error(camera + scale + K + T + "depth_image_width_0: 320\ndepth_image_height_0: 0\n"),
             Catch::Contains("calib.yaml: depth_image_height_0: expected 16..4096 pixels, got 0"));
  CHECK_THAT(error(camera + scale + K + T + "depth_image_width_0: 320.5\ndepth_image_height_0: 240\n"),
             Catch::Contains("calib.yaml: depth_image_width_0: missing or not an integer"));
}

TEST_CASE("OpenCV stereo_calib intrinsics.yml / extrinsics.yml are read with camera 0 as the world", "[scenarios]") {
  const auto dir = test::scratch("stereo_calib");
  {
    cv::FileStorage in((dir / "intrinsics.yml").string(), cv::FileStorage::WRITE);
    const cv::Mat M = (cv::Mat_<double>(3, 3) << 700, 0, 320, 0, 700, 240, 0, 0, 1);
    in << "M1" << M << "D1" << cv::Mat::zeros(1, 5, CV_64F) << "M2" << M << "D2" << cv::Mat::zeros(1, 14, CV_64F);
    cv::FileStorage ex((dir / "extrinsics.yml").string(), cv::FileStorage::WRITE);
    ex << "R" << cv::Mat::eye(3, 3, CV_64F) << "T" << (cv::Mat_<double>(3, 1) << -120.0, 0, 0);
  }
  const Calibration c = read_stereo_calib(dir / "intrinsics.yml", dir / "extrinsics.yml", 640, 480, CalibUnit::kMillimetre);  // T in mm
  REQUIRE(c.cameras.size() == 2);
  CHECK(c.cameras[0].T_cam_world.matrix() == Mat4::Identity());
  CHECK(c.stereo_T().isApprox(Vec3(-0.12, 0, 0)));
  CHECK(c.cameras[1].D.size() == 14);
  CHECK_THROWS_WITH(read_stereo_calib(dir / "extrinsics.yml", dir / "extrinsics.yml", 640, 480),
                    Catch::Contains("extrinsics.yml: M1: missing"));
  // The same T read in metres: a 120 m baseline, the unit probably meant named.
  CHECK_THROWS_WITH(read_stereo_calib(dir / "intrinsics.yml", dir / "extrinsics.yml", 640, 480),
                    Catch::Contains("extrinsics.yml: T: a stereo baseline of 120 m (T read in m) is over 5 m; T is probably in millimetres: --calib-unit mm"));
  {
    cv::FileStorage ex((dir / "extrinsics.yml").string(), cv::FileStorage::WRITE);
    ex << "R" << cv::Mat::eye(3, 3, CV_64F) << "T" << (cv::Mat_<double>(3, 1) << -0.12, 0, 0);
  }
  CHECK(read_stereo_calib(dir / "intrinsics.yml", dir / "extrinsics.yml", 640, 480).stereo_T().isApprox(Vec3(-0.12, 0, 0)));
  CHECK_THROWS_WITH(read_stereo_calib(dir / "intrinsics.yml", dir / "extrinsics.yml", 640, 480, CalibUnit::kMillimetre),
                    Catch::Contains("extrinsics.yml: T: a stereo baseline of 0.00012 m (T read in mm) is under 1 mm; T is probably in metres: --calib-unit m"));
  CHECK(parse_calib_unit("mm", "--calib-unit") == CalibUnit::kMillimetre);
  CHECK_THROWS_WITH(parse_calib_unit("cm", "--calib-unit"), "--calib-unit: expected m or mm, got 'cm'");
}

TEST_CASE("init files: a whole state file or the minimal format, joints by name, errors naming the field",
          "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("piston"));
  const Mechanism& m = s.mechanism;
  const int crank = s.mechanism_model().joint_index("crank");
  const int rod = s.mechanism_model().joint_index("rod");
  REQUIRE(crank >= 0);
  REQUIRE(rod >= 0);
  const auto dir = test::scratch("init");

  // A state file (gt.json's frame 0): every joint known.
  StateFile gt = make_state_file(m);
  const State truth = ground_truth_state(s, 3);
  gt.frames.push_back(make_state_frame(m, truth, 0));
  write_state_file(gt, dir / "gt.json");
  const InitialState full = read_initial_state(dir / "gt.json", m);
  CHECK(full.complete());
  CHECK(full.joints == truth.theta);
  CHECK(full.T_world_base.matrix() == truth.T_world_base.matrix());

  // The minimal format: the base pose and a subset of the joints, in degrees.
  test::write_file(dir / "init.json", R"({"format": "lctrack-init/1", "mechanism": "piston",
    "base": {"position_m": [0.01, 0, 0.048], "rpy_deg": [0, 0, 90]}, "joints_deg": {"crank": 30}})");
  const InitialState minimal = read_initial_state(dir / "init.json", m);
  CHECK_FALSE(minimal.complete());
  CHECK(minimal.known[crank]);
  CHECK_FALSE(minimal.known[rod]);
  CHECK(minimal.joints[crank] == Approx(30.0 * M_PI / 180.0).epsilon(1e-15));
  CHECK(minimal.joints[rod] == 0.0);
  CHECK(minimal.T_world_base.translation().isApprox(Vec3(0.01, 0, 0.048)));
  CHECK((minimal.T_world_base.linear() * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
  test::write_file(dir / "bare.json", R"({"format": "lctrack-init/1", "base": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})");
  const InitialState bare = read_initial_state(dir / "bare.json", m);
  CHECK(std::none_of(bare.known.begin(), bare.known.end(), [](bool k) { return k; }));

  const auto error = [&](const std::string& text) {
    test::write_file(dir / "bad.json", text);
    try {
      read_initial_state(dir / "bad.json", m);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string base = R"("base": {"position_m": [0, 0, 0.048]})";
  CHECK(error(R"({"format": "lctrack-init/1", )" + base + "}") == "(no error)");
  CHECK_THAT(error(R"({"format": "lctrack-init/1"})"), Catch::Contains("bad.json: base: missing required field"));
  CHECK_THAT(error(R"({"format": "lctrack-init/1", )" + base + R"(, "joints_deg": {"krank": 3}})"),
             Catch::Contains("bad.json: joints_deg.krank: no joint of that name in mechanism 'piston'"));
  CHECK_THAT(error(R"({"format": "lctrack-init/1", )" + base + R"(, "joints_mm": {"crank": 3}})"),
             Catch::Contains("bad.json: joints_mm.crank: is a revolute joint: give it in joints_deg"));
  CHECK_THAT(error(R"({"format": "lctrack-init/1", )" + base + R"(, "joint_deg": {"crank": 3}})"),
             Catch::Contains("bad.json: joint_deg: unknown key"));
  CHECK_THAT(error(R"({"format": "lctrack-init/1", )" + base + R"(, "joints_deg": {"crank": "3"}})"),
             Catch::Contains("bad.json: joints_deg.crank: expected a number"));
  CHECK_THAT(error(R"({"format": "lctrack-init/1", "base": {"positon_m": [0, 0, 0.048]}})"),
             Catch::Contains("bad.json: base.positon_m: unknown key (expected position_m and rpy_deg, or matrix)"));
  CHECK_THAT(error(R"({"format": "lctrack-init/1", "base": {}})"),
             Catch::Contains("bad.json: base: expected \"position_m\" (with \"rpy_deg\") or \"matrix\""));
  CHECK_THAT(error(R"({"format": "lctrack-init/1", )" + base + R"(, "joints_deg": [3]})"),
             Catch::Contains("bad.json: joints_deg: expected an object {joint name: value}"));
  CHECK_THAT(error(R"({"format": "lctrack-init/1", "mechanism": "fourbar", )" + base + "}"),
             Catch::Contains("bad.json: mechanism: expected 'piston' (the model's), got 'fourbar'"));
  CHECK_THAT(error(R"({"format": "lctrack-init/2", )" + base + "}"),
             Catch::Contains("bad.json: format: expected \"lctrack-state/1\" or \"lctrack-init/1\", got \"lctrack-init/2\""));
  // A state file of another mechanism, by name or by its joints.
  StateFile renamed = gt;
  renamed.mechanism = "fourbar";
  write_state_file(renamed, dir / "renamed.json");
  try {
    read_initial_state(dir / "renamed.json", m);
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("renamed.json: mechanism: expected 'piston' (the model's), got 'fourbar'"));
  }
  StateFile other = gt;
  other.joints[rod] = "conrod";
  write_state_file(other, dir / "other.json");
  try {
    read_initial_state(dir / "other.json", m);
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("other.json: joints[" + std::to_string(rod) + "]: expected 'rod', got 'conrod'"));
  }
}
