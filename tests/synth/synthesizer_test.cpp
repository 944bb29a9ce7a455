#include "synth/synthesizer.hpp"
#include "tests/synth/synth_test_util.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/constraints.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "render/link_models.hpp"
#include "render/renderer.hpp"
#include "scenarios/calib_io.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/mesh_io.hpp"
#include "scenarios/state_io.hpp"

using namespace lct;
namespace fs = std::filesystem;

namespace {

const fs::path& kPiston = test::kPistonScenario;

fs::path scratch(const std::string& name) { return test::scratch("synth", name); }

Scenario small_piston(int frames, bool dressed) {
  Scenario s = load_scenario(kPiston);
  synth::SynthOverrides o;
  o.frames = frames;
  o.width = 160;
  o.height = 120;
  if (dressed) {
    o.background = Background::kClutter;
    o.distractors = 2;
    o.noise_sigma = 3.0;
  } else {
    o.background = Background::kPlain;
    o.distractors = 0;
    o.noise_sigma = 0.0;
    o.occluder = false;
  }
  synth::apply_overrides(s, o);
  return s;
}

using test::bytes_of;
using test::tree;

}  // namespace

TEST_CASE("a sequence directory follows the contract and its ground truth holds every constraint", "[synth]") {
  const Scenario s = small_piston(6, true);
  synth::SynthOptions opt;
  opt.out = scratch("contract");
  const synth::SynthSummary sum = synth::synthesize(s, opt);
  CHECK(sum.frames_written == 6);
  for (const char* f : {"scenario.json", "calib.yaml", "init.json", "gt.json"}) CHECK(fs::exists(opt.out / f));
  for (int c = 0; c < 2; ++c) {
    for (int f = 0; f < 6; ++f) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", f);
      const cv::Mat img = cv::imread((opt.out / ("cam" + std::to_string(c)) / name).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat mask = cv::imread((opt.out / ("mask" + std::to_string(c)) / name).string(), cv::IMREAD_UNCHANGED);
      REQUIRE(img.type() == CV_8UC3);
      REQUIRE(mask.type() == CV_8UC1);
      CHECK(img.size() == cv::Size(160, 120));
      CHECK(mask.size() == cv::Size(160, 120));
      double max_label = 0;
      cv::minMaxLoc(mask, nullptr, &max_label);
      CHECK(max_label <= s.mechanism.num_links());
      CHECK(cv::countNonZero(mask) > 200);  // the mechanism is in view
    }
  }
  const StateFile gt = read_state_file(opt.out / "gt.json");
  REQUIRE(gt.frames.size() == 6);
  ChainData data = make_chain_data(s.mechanism);
  for (const StateFrame& f : gt.frames) {
    forward_kinematics(s.mechanism, to_state(f), data);
    CHECK(constraint_deviation(s.mechanism, data) < 1e-9);
    for (int k = 0; k < s.mechanism.num_links(); ++k) {
      CHECK((data.T_world_link[k].matrix() - f.T_world_link[k].matrix()).norm() < 1e-12);
    }
  }
  const StateFile init = read_state_file(opt.out / "init.json");
  REQUIRE(init.frames.size() == 1);
  CHECK(init.frames[0].joints == gt.frames[0].joints);
  // The copied scenario loads and is self-contained (meshes inside the sequence).
  const Scenario back = load_scenario(opt.out / "scenario.json");
  CHECK(back.motion.frames == 6);
  for (const fs::path& m : back.link_mesh_files) {
    if (!m.empty()) CHECK(fs::weakly_canonical(m).string().rfind(fs::weakly_canonical(opt.out).string(), 0) == 0);
  }
}

TEST_CASE("calib.yaml loads with cv::FileStorage and R, T relate the two cameras", "[synth]") {
  const Scenario s = small_piston(1, false);
  synth::SynthOptions opt;
  opt.out = scratch("calib");
  synth::synthesize(s, opt);
  cv::FileStorage fs_in((opt.out / "calib.yaml").string(), cv::FileStorage::READ);
  REQUIRE(fs_in.isOpened());
  CHECK(static_cast<int>(fs_in["num_cameras"]) == 2);
  CHECK(static_cast<int>(fs_in["image_width"]) == 160);
  cv::Mat T0, T1, R, T;
  fs_in["T_cam_world_0"] >> T0;
  fs_in["T_cam_world_1"] >> T1;
  fs_in["R"] >> R;
  fs_in["T"] >> T;
  const cv::Mat T10 = T1 * T0.inv();
  CHECK(cv::norm(T10(cv::Rect(0, 0, 3, 3)) - R) < 1e-9);
  CHECK(cv::norm(T10(cv::Rect(3, 0, 1, 3)) - T.reshape(1, 3)) < 1e-9);
  // K was scaled with the image: 640 → 160 is a factor 4 about pixel centres.
  cv::Mat K0;
  fs_in["K_0"] >> K0;
  CHECK(K0.at<double>(0, 0) == Approx(s.cameras[0].camera.K(0, 0)));
  CHECK(K0.at<double>(0, 2) == Approx((319.5 + 0.5) / 4.0 - 0.5));
}

TEST_CASE("masks equal the renderer's link ids of the ground-truth state", "[synth]") {
  const Scenario s = small_piston(3, false);
  synth::SynthOptions opt;
  opt.out = scratch("masks");
  synth::synthesize(s, opt);
  const StateFile gt = read_state_file(opt.out / "gt.json");
  render::Renderer renderer(160, 120);
  renderer.set_links(render::link_models(s.mechanism, s.link_meshes));
  render::RenderRequest req;
  req.color = false;
  req.depth = false;
  for (int f = 0; f < 3; ++f) {
    for (int c = 0; c < 2; ++c) {
      const render::RenderOutput r = renderer.render(s.cameras[c].camera, gt.frames[f].T_world_link, req);
      cv::Mat ids8;
      r.ids.convertTo(ids8, CV_8U);
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", f);
      const cv::Mat mask = cv::imread((opt.out / ("mask" + std::to_string(c)) / name).string(), cv::IMREAD_UNCHANGED);
      CHECK(cv::countNonZero(mask != ids8) == 0);
    }
  }
}

TEST_CASE("the same seed gives identical files, another seed other clutter", "[synth]") {
  const Scenario s = small_piston(2, true);
  synth::SynthOptions a, b, c;
  a.out = scratch("seed_a");
  b.out = scratch("seed_b");
  c.out = scratch("seed_c");
  synth::synthesize(s, a);
  synth::synthesize(s, b);
  Scenario other = s;
  other.scene.seed = s.scene.seed + 1;
  synth::synthesize(other, c);
  const auto ta = tree(a.out), tb = tree(b.out);
  CHECK(ta == tb);
  CHECK(bytes_of(a.out / "cam0/000000.png") != bytes_of(c.out / "cam0/000000.png"));
  // The mechanism is where it was: ground truth does not depend on the seed.
  CHECK(bytes_of(a.out / "gt.json") == bytes_of(c.out / "gt.json"));
}

TEST_CASE("shards written into one directory equal a single run byte for byte", "[synth]") {
  const Scenario s = small_piston(5, true);
  synth::SynthOptions single;
  single.out = scratch("single");
  synth::synthesize(s, single);
  const fs::path sharded = scratch("sharded");
  CHECK(test::synthesize_in_shards(s, sharded, 3) == std::vector<int>{2, 2, 1});
  CHECK(test::tree_without_manifests(single.out) == test::tree_without_manifests(sharded));
  // Each shard keeps its own manifest; together they mark the directory complete.
  for (int i = 0; i < 3; ++i) CHECK(read_manifest(manifest_path(sharded, i, 3)).status == ManifestStatus::kComplete);
  CHECK_FALSE(fs::exists(sharded / "manifest.json"));
  CHECK(check_sequence_complete(sharded).manifests == 3);
  CHECK(check_sequence_complete(single.out).manifests == 1);
}

TEST_CASE("a non-empty output directory is refused without --force", "[synth]") {
  const Scenario s = small_piston(1, false);
  synth::SynthOptions opt;
  opt.out = scratch("nonempty");
  fs::create_directories(opt.out);
  std::ofstream(opt.out / "someone_elses_file.txt") << "keep me";
  CHECK_THROWS_WITH(synth::synthesize(s, opt), Catch::Contains("not empty") && Catch::Contains("--force"));
  // A shard of a different sequence is refused too.
  opt.shard_count = 2;
  CHECK_THROWS_AS(synth::synthesize(s, opt), InputError);
  opt.shard_count = 1;
  opt.force = true;
  CHECK(synth::synthesize(s, opt).frames_written == 1);
  CHECK(fs::exists(opt.out / "someone_elses_file.txt"));
}

TEST_CASE("bad overrides are rejected with the flag named", "[synth]") {
  Scenario s = load_scenario(kPiston);
  synth::SynthOverrides frames0;
  frames0.frames = 0;
  CHECK_THROWS_WITH(synth::apply_overrides(s, frames0), Catch::Contains("--frames"));
  synth::SynthOverrides size0;
  size0.width = 0;
  size0.height = 10;
  CHECK_THROWS_WITH(synth::apply_overrides(s, size0), Catch::Contains("--size"));
  synth::SynthOverrides noise;
  noise.noise_sigma = -1;
  CHECK_THROWS_WITH(synth::apply_overrides(s, noise), Catch::Contains("--noise"));
  synth::SynthOverrides dist;
  dist.distortion = std::vector<double>{0.1, 0.2};
  CHECK_THROWS_WITH(synth::apply_overrides(s, dist), Catch::Contains("--distortion"));
}

TEST_CASE("lens distortion is applied to colour and masks alike and recorded in calib.yaml", "[synth]") {
  Scenario ideal = small_piston(1, false);
  synth::SynthOverrides larger;  // at 160x120 the lens moves the object's edges by < 0.5 px
  larger.width = 320;
  larger.height = 240;
  synth::apply_overrides(ideal, larger);
  Scenario lens = ideal;
  synth::SynthOverrides o;
  o.distortion = std::vector<double>{-0.45, 0.2, 0.001, -0.001, 0.0};
  synth::apply_overrides(lens, o);
  synth::SynthOptions a, b;
  a.out = scratch("ideal");
  b.out = scratch("lens");
  synth::synthesize(ideal, a);
  synth::synthesize(lens, b);
  const Calibration calib = read_calib_yaml(b.out / "calib.yaml");
  REQUIRE(calib.cameras[0].D.size() == 5);
  CHECK(calib.cameras[0].D[0] == Approx(-0.45));
  const cv::Mat mask_ideal = cv::imread((a.out / "mask0/000000.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat mask_lens = cv::imread((b.out / "mask0/000000.png").string(), cv::IMREAD_UNCHANGED);
  CHECK(cv::countNonZero(mask_ideal != mask_lens) > 50);  // the lens moved the silhouette
  // Undistorting the recorded mask with the recorded model gives back the ideal one.
  cv::Mat K, map1, map2, undistorted;
  cv::eigen2cv(calib.cameras[0].K, K);
  cv::initUndistortRectifyMap(K, cv::Mat(calib.cameras[0].D), cv::noArray(), K, mask_lens.size(), CV_32FC1, map1, map2);
  cv::remap(mask_lens, undistorted, map1, map2, cv::INTER_NEAREST);
  const double inter = cv::countNonZero((undistorted > 0) & (mask_ideal > 0));
  const double uni = cv::countNonZero((undistorted > 0) | (mask_ideal > 0));
  CHECK(inter / uni > 0.95);
}

TEST_CASE("blur softens the colour images but not the masks", "[synth]") {
  Scenario sharp = small_piston(1, true);
  Scenario soft = sharp;
  synth::SynthOverrides o;
  o.blur_sigma_px = 1.5;
  synth::apply_overrides(soft, o);
  synth::SynthOptions a, b;
  a.out = scratch("sharp");
  b.out = scratch("blurred");
  synth::synthesize(sharp, a);
  synth::synthesize(soft, b);
  auto sharpness = [](const fs::path& p) {
    cv::Mat grey, lap;
    cv::cvtColor(cv::imread(p.string()), grey, cv::COLOR_BGR2GRAY);
    cv::Laplacian(grey, lap, CV_64F);
    cv::Scalar mean, stddev;
    cv::meanStdDev(lap, mean, stddev);
    return stddev[0];
  };
  CHECK(sharpness(b.out / "cam0/000000.png") < 0.7 * sharpness(a.out / "cam0/000000.png"));
  CHECK(bytes_of(a.out / "mask0/000000.png") == bytes_of(b.out / "mask0/000000.png"));
  synth::SynthOverrides bad;
  bad.blur_sigma_px = -1.0;
  CHECK_THROWS_WITH(synth::apply_overrides(soft, bad), Catch::Contains("--blur"));
}

TEST_CASE("a textured link is drawn with its texture and its mesh file travels with the sequence", "[synth]") {
  Scenario s = small_piston(1, false);
  const int crank = s.link_index("crank");
  REQUIRE(crank >= 0);
  // The crank (dark grey untextured) with planar texture coordinates over
  // its x-z extent and a uniform green texture, factor 1: drawn green.
  TriMesh mesh = s.link_meshes[static_cast<std::size_t>(crank)];
  Eigen::Vector3f lo = mesh.positions[0], hi = mesh.positions[0];
  for (const auto& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  mesh.texcoords.clear();
  for (const auto& p : mesh.positions) mesh.texcoords.emplace_back((p.x() - lo.x()) / (hi.x() - lo.x()), (hi.z() - p.z()) / (hi.z() - lo.z()));
  mesh.base_color = Eigen::Vector3f::Ones();
  const cv::Mat green(4, 4, CV_8UC3, cv::Scalar(40, 200, 40));
  const fs::path dir = scratch("textured_in");
  fs::create_directories(dir);
  save_mesh_glb(mesh, dir / "crank_textured.glb", green);
  s.link_mesh_files[static_cast<std::size_t>(crank)] = dir / "crank_textured.glb";
  s.link_meshes[static_cast<std::size_t>(crank)] = load_mesh(dir / "crank_textured.glb", &s.link_textures[static_cast<std::size_t>(crank)]);
  if (static_cast<std::size_t>(crank) < s.link_mesh_transforms.size()) s.link_mesh_transforms[static_cast<std::size_t>(crank)] = MeshTransform{};
  REQUIRE(!s.link_textures[static_cast<std::size_t>(crank)].empty());

  synth::SynthOptions opt;
  opt.out = scratch("textured");
  synth::synthesize(s, opt);
  for (int c = 0; c < 2; ++c) {
    const cv::Mat color = cv::imread((opt.out / ("cam" + std::to_string(c)) / "000000.png").string(), cv::IMREAD_COLOR);
    const cv::Mat mask = cv::imread((opt.out / ("mask" + std::to_string(c)) / "000000.png").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat on_crank = mask == crank + 1;
    REQUIRE(cv::countNonZero(on_crank) > 20);
    const cv::Scalar mean = cv::mean(color, on_crank);
    INFO("camera " << c << ": mean BGR on the crank " << mean);
    CHECK(mean[1] > 2.0 * mean[0]);  // green, as the texture (untextured: dark grey)
    CHECK(mean[1] > 2.0 * mean[2]);
  }
  // The sequence's copy of the scenario loads the same texture.
  const Scenario copy = load_scenario(opt.out / "scenario.json");
  const cv::Mat& tex = copy.link_textures[static_cast<std::size_t>(crank)];
  REQUIRE(tex.size() == green.size());
  CHECK(cv::norm(tex, green, cv::NORM_INF) == 0.0);
}

TEST_CASE("huffman-only PNG encoding (synth --png-compression huffman): the colour and depth PNGs decode to the default run's pixels, the masks are the same bytes", "[synth]") {
  Scenario s = small_piston(3, true);
  synth::SynthOverrides depth;
  depth.depth = true;
  synth::apply_overrides(s, depth);
  synth::SynthOptions a, b;
  a.out = scratch("png_default");
  b.out = scratch("png_huffman");
  b.colour_depth_encoding = synth::PngEncoding::kHuffmanOnly;
  synth::synthesize(s, a);
  synth::synthesize(s, b);
  const auto ta = tree(a.out), tb = tree(b.out);
  REQUIRE(ta.size() == tb.size());
  int colour_or_depth = 0;
  for (const auto& [path, bytes] : ta) {
    REQUIRE(tb.count(path) == 1);
    const bool image = path.rfind("cam", 0) == 0 || path.rfind("depth", 0) == 0;
    if (!image || path.find(".png") == std::string::npos) {
      // masks, scenario.json, gt.json, ...; the manifests differ in the sizes they list
      if (path.rfind("manifest", 0) != 0) CHECK(bytes == tb.at(path));
      continue;
    }
    ++colour_or_depth;
    CHECK(bytes != tb.at(path));
    const cv::Mat x = cv::imread((a.out / path).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat y = cv::imread((b.out / path).string(), cv::IMREAD_UNCHANGED);
    REQUIRE_FALSE(x.empty());
    REQUIRE(x.type() == y.type());
    CHECK(cv::norm(x, y, cv::NORM_INF) == 0.0);
  }
  CHECK(colour_or_depth == 3 * 2 * 2);  // 3 frames x 2 cameras x (colour, depth)
  // The manifest lists the files as written: the sequence checks out.
  CHECK(check_sequence_complete(b.out).marked);
}
