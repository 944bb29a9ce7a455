// The sequence reader: bad input names the file; stereo_calib recordings;
// prefetch order; gt.json and masks never opened.
#include <catch2/catch.hpp>

#include <fstream>

#include <opencv2/core/persistence.hpp>

#include "core/error.hpp"
#include "tests/tracker/test_sequences.hpp"
#include "tracker/sequence.hpp"

namespace lct {
namespace {
namespace fs = std::filesystem;

fs::path base_sequence(const std::string& name) {
  const fs::path dir = test::scratch(name);
  test::SequenceSpec spec;
  spec.frames = 3;
  test::write_sequence(dir, test::piston_scenario(320, 240), spec);
  return dir;
}

std::string open_error(const fs::path& dir, bool read_all = false) {
  try {
    Sequence seq(test::sequence_options(dir, 2));
    SequenceFrame f;
    while (read_all && seq.next(&f)) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_CASE("sequence reader: opens a contract sequence in order without gt.json or masks", "[tracker][tracking]") {
  const fs::path dir = base_sequence("seq_ok");
  Sequence seq(test::sequence_options(dir, 2));
  CHECK(seq.num_frames() == 3);
  CHECK(seq.num_cameras() == 2);
  CHECK(seq.image_size() == cv::Size(320, 240));
  CHECK(seq.scenario().mechanism.name == "piston");
  CHECK(seq.init_state().joints.size() == 3);
  CHECK_FALSE(seq.needs_undistortion());
  SequenceFrame f;
  int expected = 0;
  while (seq.next(&f)) {
    CHECK(f.index == expected++);
    REQUIRE(f.images.size() == 2);
    CHECK(f.images[1].size() == cv::Size(320, 240));
    CHECK(cv::norm(f.images[0], cv::imread(seq.image_files(0)[f.index].string()), cv::NORM_INF) == 0.0);
  }
  CHECK(expected == 3);
}

TEST_CASE("sequence reader: bad input throws InputError naming the file", "[tracker][tracking]") {
  SECTION("missing init.json") {
    const fs::path dir = base_sequence("seq_no_init");
    fs::remove(dir / "init.json");
    CHECK_THAT(open_error(dir), Catch::Contains((dir / "init.json").string()));
  }
  SECTION("missing frame in the middle") {
    const fs::path dir = base_sequence("seq_gap");
    fs::remove(dir / "cam1" / "000001.png");
    CHECK_THAT(open_error(dir), Catch::Contains((dir / "cam1" / "000001.png").string()));
  }
  SECTION("missing last frame of one camera") {
    const fs::path dir = base_sequence("seq_short");
    fs::remove(dir / "cam1" / "000002.png");
    const std::string e = open_error(dir);
    CHECK_THAT(e, Catch::Contains((dir / "cam1").string()) && Catch::Contains("missing frame 2"));
  }
  SECTION("image size differs from the calibration (frame 0: on open)") {
    const fs::path dir = base_sequence("seq_size0");
    cv::imwrite((dir / "cam1" / "000000.png").string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar(1, 2, 3)));
    CHECK_THAT(open_error(dir), Catch::Contains((dir / "cam1" / "000000.png").string()) && Catch::Contains("160x120"));
  }
  SECTION("image size differs mid-sequence (on decode)") {
    const fs::path dir = base_sequence("seq_size2");
    cv::imwrite((dir / "cam0" / "000002.png").string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar(1, 2, 3)));
    CHECK(open_error(dir, false).empty());
    CHECK_THAT(open_error(dir, true), Catch::Contains((dir / "cam0" / "000002.png").string()));
  }
  SECTION("unreadable PNG") {
    const fs::path dir = base_sequence("seq_garbage");
    std::ofstream(dir / "cam0" / "000001.png", std::ios::trunc) << "garbage, not a PNG";
    CHECK_THAT(open_error(dir, true), Catch::Contains((dir / "cam0" / "000001.png").string()) &&
                                          Catch::Contains("unreadable"));
  }
  SECTION("camera count mismatch") {
    const fs::path dir = base_sequence("seq_cams");
    fs::copy(dir / "cam1", dir / "cam2");
    CHECK_THAT(open_error(dir), Catch::Contains((dir / "calib.yaml").string()) && Catch::Contains("3 image folder"));
  }
  SECTION("missing calibration") {
    const fs::path dir = base_sequence("seq_nocalib");
    fs::remove(dir / "calib.yaml");
    CHECK_THAT(open_error(dir), Catch::Contains((dir / "calib.yaml").string()));
  }
}

TEST_CASE("sequence reader: a real-recording layout (stereo_calib, left/right, --model mechanism, distortion)",
          "[tracker][tracking]") {
  const fs::path dir = base_sequence("seq_real");
  const Calibration calib = read_calib_yaml(dir / "calib.yaml");
  {
    cv::FileStorage in((dir / "intrinsics.yml").string(), cv::FileStorage::WRITE);
    for (int i = 0; i < 2; ++i) {
      cv::Mat K(3, 3, CV_64F);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) K.at<double>(r, c) = calib.cameras[i].K(r, c);
      in << (i == 0 ? "M1" : "M2") << K;
      in << (i == 0 ? "D1" : "D2") << (cv::Mat_<double>(1, 5) << (i == 0 ? -0.1 : 0.0), 0, 0, 0, 0);
    }
    cv::FileStorage ex((dir / "extrinsics.yml").string(), cv::FileStorage::WRITE);
    cv::Mat R(3, 3, CV_64F), T(3, 1, CV_64F);
    const Mat3 R_e = calib.stereo_R();
    const Vec3 T_e = calib.stereo_T();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R.at<double>(r, c) = R_e(r, c);
      T.at<double>(r) = T_e(r);
    }
    ex << "R" << R << "T" << T;
  }
  fs::remove(dir / "calib.yaml");
  fs::remove(dir / "scenario.json");
  fs::rename(dir / "cam0", dir / "left");
  fs::rename(dir / "cam1", dir / "right");
  const fs::path model = fs::path(LCTRACK_SOURCE_DIR) / "scenarios/piston/mechanism.json";
  Sequence seq(test::sequence_options(dir, 1, model));
  CHECK(seq.num_cameras() == 2);
  CHECK(seq.num_frames() == 3);
  CHECK(seq.scenario().mechanism.name == "piston");
  CHECK(seq.cameras()[0].K(0, 0) == Approx(calib.cameras[0].K(0, 0)));
  // World = camera 0: camera 1 sits at the stereo baseline.
  CHECK((seq.cameras()[1].T_cam_world.translation() - calib.stereo_T()).norm() < 1e-9);
  CHECK(seq.needs_undistortion());
  SequenceFrame f;
  REQUIRE(seq.next(&f));
  cv::Mat und0, und1;
  seq.undistort(0, f.images[0], &und0);
  seq.undistort(1, f.images[1], &und1);
  CHECK(cv::norm(und0, f.images[0], cv::NORM_L1) > 0.0);   // k1 = -0.1 moves pixels
  CHECK(cv::norm(und1, f.images[1], cv::NORM_INF) == 0.0); // no distortion: unchanged
}

TEST_CASE("sequence reader: a tracking model (lctrack-model/1) gives the mechanism and the tracker options",
          "[tracker][tracking]") {
  const fs::path dir = base_sequence("seq_tracking_model");
  // The sequence's scenario.json plays no part: remove it, as a recording has none.
  const TrackerOptions sequence_options = load_scenario(dir / "scenario.json").tracker;
  fs::remove(dir / "scenario.json");
  const fs::path mechanism = fs::path(LCTRACK_SOURCE_DIR) / "scenarios/piston/mechanism.json";
  const fs::path model = dir / "recording_model.json";
  std::ofstream(model) << R"({"format": "lctrack-model/1", "mechanism": ")" << mechanism.string()
                       << R"(", "tracker": {"segmentation": {"iterations": 7}, "constraints": "hard"}})";
  SequenceOptions options;
  options.dir = dir;
  options.model = model;
  Sequence seq(options);
  CHECK(seq.scenario().name == "piston");  // the mechanism's, as the model names none
  CHECK(seq.scenario().mechanism.num_links() == 4);
  CHECK(seq.scenario().cameras.empty());
  CHECK(seq.scenario().tracker.segmentation.iterations == 7);
  CHECK(seq.scenario().tracker.solver.constraint_mode == ConstraintMode::kHard);
  REQUIRE(sequence_options.segmentation.iterations != 7);
  // Every option the model leaves out keeps its default.
  CHECK(seq.scenario().tracker.segmentation.window_px == TrackerOptions().segmentation.window_px);

  std::ofstream(model) << R"({"format": "lctrack-model/1", "mechanism": ")" << mechanism.string()
                       << R"(", "tracker": {"segmentation": {"iterations": -1}}})";
  try {
    Sequence bad(options);
    FAIL("a bad tracker option was accepted");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("recording_model.json: tracker.segmentation.iterations:"));
  }
}

}  // namespace
}  // namespace lct
