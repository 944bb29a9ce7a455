// Depth images through the sequence reader: registered depth is read as the
// colour camera's Z; a depth camera of its own (another pose, intrinsics and
// resolution) is reprojected into the colour camera and agrees with the
// colour camera's own rendered depth; the default modalities follow what
// the sequence provides; bad depth input names the file.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "scenarios/io_util.hpp"
#include "tests/tracker/test_sequences.hpp"
#include "tracker/sequence.hpp"
#include "tracker/tracker.hpp"

namespace lct {
namespace {
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

constexpr double kScaleMm = 0.1;

/// The scenario's calibration with registered depth (the colour cameras'
/// own) at kScaleMm in every camera.
Calibration registered_depth_calibration(const Scenario& sc) {
  Calibration calib = calibration_from_scenario(sc);
  for (CalibratedCamera& c : calib.cameras) {
    c.depth = DepthCalibration{};
    c.depth->scale_mm = kScaleMm;
  }
  return calib;
}

/// Camera-frame Z of the piston at frame 0 seen by `cam` (m, 0 = nothing).
cv::Mat render_depth(const Scenario& sc, const PinholeCamera& cam) {
  render::Renderer renderer(std::max(cam.width, sc.cameras[0].camera.width),
                            std::max(cam.height, sc.cameras[0].camera.height));
  renderer.set_links(render::link_models(sc.mechanism, sc.link_meshes));
  ChainData data = make_chain_data(sc.mechanism);
  forward_kinematics(sc.mechanism, ground_truth_state(sc, 0), data);
  render::RenderRequest req;
  req.color = false;
  req.ids = false;
  req.depth = true;
  return renderer.render(cam, data.T_world_link, req).depth;
}

void write_depth_png(const fs::path& file, const cv::Mat& z_m) {
  cv::Mat raw;
  z_m.convertTo(raw, CV_16U, 1e3 / kScaleMm);
  fs::create_directories(file.parent_path());
  cv::imwrite(file.string(), raw);
}

/// A 3-frame piston sequence whose depth is that of frame 0 in every frame
/// (the reader is under test, not the motion), written by `depth_of(c)`.
fs::path depth_sequence(const std::string& name, const Scenario& sc, const Calibration& calib,
                        const std::function<cv::Mat(int)>& depth_of) {
  const fs::path dir = test::scratch(name);
  test::SequenceSpec spec;
  spec.frames = 3;
  test::write_sequence(dir, sc, spec);
  write_calib_yaml(calib, dir / "calib.yaml");
  for (int c = 0; c < static_cast<int>(calib.cameras.size()); ++c)
    for (int f = 0; f < spec.frames; ++f) {
      char file[32];
      std::snprintf(file, sizeof(file), "%06d.png", f);
      write_depth_png(dir / ("depth" + std::to_string(c)) / file, depth_of(c));
    }
  return dir;
}

TEST_CASE("depth sequence: registered depth is the colour camera's Z in metres", "[tracker][depth]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const Calibration calib = registered_depth_calibration(sc);
  std::vector<cv::Mat> truth;
  for (const CameraSpec& c : sc.cameras) truth.push_back(render_depth(sc, c.camera));
  const fs::path dir = depth_sequence("depth_registered", sc, calib, [&](int c) { return truth[c]; });

  Sequence seq(test::sequence_options(dir));
  REQUIRE(seq.any_depth());
  SequenceFrame f;
  REQUIRE(seq.next(&f));
  REQUIRE(f.depth.size() == 2);
  for (int c = 0; c < 2; ++c) {
    cv::Mat z;
    seq.depth_to_camera(c, f.depth[c], &z);
    REQUIRE(z.type() == CV_32FC1);
    // Quantised to 0.1 mm.
    CHECK(cv::norm(z, truth[c], cv::NORM_INF) <= 0.5 * kScaleMm * 1e-3 + 1e-7);
  }
}

TEST_CASE("depth sequence: a depth camera of its own is reprojected into the colour camera", "[tracker][depth]") {
  const Scenario sc = test::piston_scenario(320, 240);
  Calibration calib = calibration_from_scenario(sc);
  std::vector<PinholeCamera> depth_cams;
  for (std::size_t c = 0; c < calib.cameras.size(); ++c) {
    // 25 mm beside the colour camera, turned 2 degrees, at 240 x 180 with
    // its own focal length: what an RGB-D sensor's two cameras look like.
    DepthCalibration d;
    d.scale_mm = kScaleMm;
    d.registered = false;
    d.image_width = 240;
    d.image_height = 180;
    d.K << 200.0, 0.0, 121.0, 0.0, 200.0, 88.0, 0.0, 0.0, 1.0;
    d.T_depth_cam = SE3::Identity();
    d.T_depth_cam.linear() = Eigen::AngleAxisd(2.0 * M_PI / 180.0, Vec3::UnitY()).toRotationMatrix();
    d.T_depth_cam.translation() = Vec3(-0.025, 0.0, 0.0);
    calib.cameras[c].depth = d;
    PinholeCamera cam;
    cam.K = d.K;
    cam.width = d.image_width;
    cam.height = d.image_height;
    cam.T_cam_world = d.T_depth_cam * calib.cameras[c].T_cam_world;
    depth_cams.push_back(cam);
  }
  const fs::path dir =
      depth_sequence("depth_unregistered", sc, calib, [&](int c) { return render_depth(sc, depth_cams[c]); });

  Sequence seq(test::sequence_options(dir));
  SequenceFrame f;
  REQUIRE(seq.next(&f));
  for (int c = 0; c < 2; ++c) {
    const cv::Mat truth = render_depth(sc, sc.cameras[c].camera);
    cv::Mat z;
    seq.depth_to_camera(c, f.depth[c], &z);
    REQUIRE(z.size() == truth.size());
    // Where the colour camera sees the model away from its edges (an edge
    // pixel may see what the depth camera sees beside it), the reprojected
    // depth is there and equals the colour camera's own Z.
    cv::Mat inner;
    cv::erode(truth > 0.0f, inner, cv::Mat(), cv::Point(-1, -1), 2);
    std::vector<double> err;
    int covered = 0, total = 0;
    for (int y = 0; y < z.rows; ++y)
      for (int x = 0; x < z.cols; ++x) {
        if (!inner.at<std::uint8_t>(y, x)) continue;
        ++total;
        if (z.at<float>(y, x) <= 0.0f) continue;
        ++covered;
        err.push_back(std::abs(z.at<float>(y, x) - truth.at<float>(y, x)));
      }
    REQUIRE(total > 500);
    INFO("camera " << c << ": " << covered << " of " << total << " inner model pixels covered");
    CHECK(covered >= 0.97 * total);
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    CHECK(err[err.size() / 2] < 0.5e-3);  // median under 0.5 mm
  }
}

TEST_CASE("depth sequence: the default modalities use what the sequence provides", "[tracker][depth]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const Calibration calib = registered_depth_calibration(sc);
  const cv::Mat z = render_depth(sc, sc.cameras[0].camera);
  const fs::path with_depth = depth_sequence("depth_defaults", sc, calib, [&](int) { return z; });
  const fs::path colour_only = test::scratch("depth_defaults_colour");
  test::SequenceSpec one_frame;
  one_frame.frames = 1;
  test::write_sequence(colour_only, sc, one_frame);
  const auto modalities = [](const fs::path& dir, TrackProfile profile, const nlohmann::json& overrides) {
    TrackRunOptions run;
    run.sequence = test::sequence_options(dir);
    run.profile = profile;
    run.overrides = overrides;
    return tracker_options_for(Sequence(run.sequence), run).modalities;
  };
  using Names = std::vector<std::string>;
  const nlohmann::json none = nlohmann::json::object();
  REQUIRE(TrackerOptions().modalities == Names{"silhouette", "depth"});
  // The paper profile: the level set, and with depth the region lines beside it.
  CHECK(modalities(colour_only, TrackProfile::kPaper, none) == Names{"silhouette"});
  CHECK(modalities(with_depth, TrackProfile::kPaper, none) == Names{"silhouette", "region", "depth"});
  // The fast profile: the region lines in the level set's place.
  CHECK(modalities(colour_only, TrackProfile::kFast, none) == Names{"region"});
  CHECK(modalities(with_depth, TrackProfile::kFast, none) == Names{"region", "depth"});
  // A list given is kept as it is, the default's own included.
  CHECK(modalities(with_depth, TrackProfile::kPaper, {{"modalities", {"silhouette", "depth"}}}) ==
        Names{"silhouette", "depth"});
  CHECK(modalities(with_depth, TrackProfile::kPaper, {{"modalities", {"silhouette"}}}) == Names{"silhouette"});
  // So is a scenario file's own list; one equal to the default (synth
  // writes every option) counts as the default.
  const fs::path scenario = with_depth / "scenario.json";
  nlohmann::json j = nlohmann::json::parse(read_text_file(scenario), nullptr, true, true);
  REQUIRE(j["tracker"]["modalities"] == nlohmann::json({"silhouette", "depth"}));
  CHECK(modalities(with_depth, TrackProfile::kPaper, none) == Names{"silhouette", "region", "depth"});
  j["tracker"]["modalities"] = {"depth", "silhouette"};
  std::ofstream(scenario) << j.dump();
  CHECK(modalities(with_depth, TrackProfile::kPaper, none) == Names{"depth", "silhouette"});
}

TEST_CASE("depth sequence: with depth reading off, the frames decoded from then on come without depth",
          "[tracker][depth]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const cv::Mat z = render_depth(sc, sc.cameras[0].camera);
  const fs::path dir = depth_sequence("depth_read_off", sc, registered_depth_calibration(sc), [&](int) { return z; });
  SequenceOptions options = test::sequence_options(dir);
  REQUIRE(options.prefetch_depth == 2);  // frames 0 and 1 are queued in the constructor
  Sequence seq(options);
  seq.set_read_depth(false);
  SequenceFrame f;
  // Frames 0 and 1 were queued for decoding before the call: either way.
  REQUIRE(seq.next(&f));
  CHECK((f.depth.empty() || f.depth.size() == 2));
  REQUIRE(seq.next(&f));
  REQUIRE(seq.next(&f));
  CHECK(f.index == 2);
  CHECK(f.depth.empty());
  CHECK(f.images.size() == 2);
  CHECK_FALSE(seq.next(&f));
}

TEST_CASE("depth sequence: bad depth input names the file", "[tracker][depth][bad_input]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const Calibration calib = registered_depth_calibration(sc);
  const cv::Mat z = render_depth(sc, sc.cameras[0].camera);
  const auto open = [](const fs::path& dir) {
    Sequence seq(test::sequence_options(dir));
    SequenceFrame f;
    while (seq.next(&f)) {
    }
  };
  SECTION("a missing depth folder") {
    const fs::path dir = depth_sequence("depth_missing", sc, calib, [&](int) { return z; });
    fs::remove_all(dir / "depth1");
    CHECK_THROWS_WITH(open(dir), Contains("depth1: missing") && Contains("depth_scale_mm_1"));
  }
  SECTION("depth folders without a scale") {
    Calibration plain = calibration_from_scenario(sc);
    const fs::path dir = depth_sequence("depth_no_scale", sc, plain, [&](int) { return z; });
    CHECK_THROWS_WITH(open(dir), Contains("depth0: depth images without a scale"));
  }
  SECTION("an 8-bit depth image") {
    const fs::path dir = depth_sequence("depth_8bit", sc, calib, [&](int) { return z; });
    cv::imwrite((dir / "depth0" / "000002.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(9)));
    CHECK_THROWS_WITH(open(dir), Contains("depth0/000002.png: expected a 16-bit single-channel depth PNG"));
  }
  SECTION("a depth image of another size") {
    const fs::path dir = depth_sequence("depth_size", sc, calib, [&](int) { return z; });
    cv::imwrite((dir / "depth1" / "000000.png").string(), cv::Mat(120, 160, CV_16UC1, cv::Scalar(9)));
    CHECK_THROWS_WITH(open(dir), Contains("depth1/000000.png: depth image size 160x120 differs"));
  }
  SECTION("a frame missing") {
    const fs::path dir = depth_sequence("depth_short", sc, calib, [&](int) { return z; });
    fs::remove(dir / "depth0" / "000002.png");
    CHECK_THROWS_WITH(open(dir), Contains("depth0: 2 depth frames, expected one per colour frame (3)"));
  }
}

}  // namespace
}  // namespace lct
