#include "synth/synthesizer.hpp"
#include "tests/synth/synth_test_util.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

#include "render/link_models.hpp"
#include "render/renderer.hpp"
#include "scenarios/calib_io.hpp"
#include "scenarios/state_io.hpp"
#include "synth/scene.hpp"

using namespace lct;
namespace fs = std::filesystem;

namespace {

const fs::path& kPiston = test::kPistonScenario;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;

int zeros(const cv::Mat& m) { return static_cast<int>(m.total()) - cv::countNonZero(m); }

fs::path scratch(const std::string& name) { return test::scratch("synth_depth", name); }

std::string frame_file(int f) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", f);
  return name;
}

cv::Mat read_image(const fs::path& dir, const std::string& folder, int c, int f) {
  return cv::imread((dir / (folder + std::to_string(c)) / frame_file(f)).string(), cv::IMREAD_UNCHANGED);
}

using test::bytes_of;
using test::tree;

/// The 160x120 piston on a plain background without dressing, depth on for
/// both cameras with the noise model on or off.
Scenario depth_piston(int frames, bool noise, int width = 160, int height = 120) {
  Scenario s = load_scenario(kPiston);
  synth::SynthOverrides o;
  o.frames = frames;
  o.width = width;
  o.height = height;
  o.background = Background::kPlain;
  o.distractors = 0;
  o.noise_sigma = 0.0;
  o.occluder = false;
  o.depth = true;
  synth::apply_overrides(s, o);
  for (CameraSpec& c : s.cameras) c.depth.noise.enabled = noise;
  return s;
}

fs::path synthesize_to(const Scenario& s, const std::string& name) {
  synth::SynthOptions opt;
  opt.out = scratch(name);
  synth::synthesize(s, opt);
  return opt.out;
}

/// K⁻¹ (u, v, 1): the camera-frame ray through a pixel centre, z = 1.
Vec3 ray(const Mat3& K, int x, int y) { return K.inverse() * Vec3(x, y, 1.0); }

/// Distance from p to the triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double mesh_distance(const TriMesh& mesh, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const Vec3 a = mesh.positions[mesh.indices[t]].cast<double>();
    const Vec3 b = mesh.positions[mesh.indices[t + 1]].cast<double>();
    const Vec3 c = mesh.positions[mesh.indices[t + 2]].cast<double>();
    best = std::min(best, point_triangle_distance(p, a, b, c));
  }
  return best;
}

/// Angle between a (camera-facing) normal and the ray back to the camera, degrees.
double grazing_angle_deg(const Vec3& normal, const Vec3& ray_cam) {
  return std::acos(std::clamp(-normal.normalized().dot(ray_cam.normalized()), -1.0, 1.0)) / kRadPerDeg;
}

}  // namespace

TEST_CASE("synth depth without noise: the renderer's Z on the links, the background plane's Z behind, points on the meshes",
          "[synth][depth]") {
  const Scenario s = depth_piston(3, false);
  const fs::path out = synthesize_to(s, "exact");
  const Calibration calib = read_calib_yaml(out / "calib.yaml");
  for (const CalibratedCamera& c : calib.cameras) {
    REQUIRE(c.depth.has_value());
    CHECK(c.depth->registered);
    CHECK(c.depth->scale_mm == 0.1);
  }
  const StateFile gt = read_state_file(out / "gt.json");
  const synth::BackgroundPlane plane = synth::SceneRenderer(s).background_plane();
  render::Renderer renderer(160, 120);
  renderer.set_links(render::link_models(s.mechanism, s.link_meshes));
  render::RenderRequest req;
  req.color = false;
  const double half_step_mm = 0.05 + 1e-3;  // quantisation, and float Z
  for (int f = 0; f < 3; ++f) {
    for (int c = 0; c < 2; ++c) {
      INFO("frame " << f << ", camera " << c);
      const PinholeCamera& cam = s.cameras[static_cast<std::size_t>(c)].camera;
      const cv::Mat depth = read_image(out, "depth", c, f);
      const cv::Mat mask = read_image(out, "mask", c, f);
      REQUIRE(depth.type() == CV_16UC1);
      REQUIRE(depth.size() == cv::Size(160, 120));
      CHECK(zeros(depth) == 0);  // without noise every pixel sees a surface
      const render::RenderOutput r = renderer.render(cam, gt.frames[static_cast<std::size_t>(f)].T_world_link, req);
      const Vec3 n_cam = cam.T_cam_world.linear() * plane.normal_world;
      const double plane_offset = n_cam.dot(cam.T_cam_world * plane.point_world);  // n · x = offset in the camera frame
      double worst_link = 0.0, worst_plane = 0.0;
      int link_pixels = 0;
      for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
          const double z_mm = depth.at<std::uint16_t>(y, x) * 0.1;
          if (r.ids.at<std::uint16_t>(y, x) > 0) {
            ++link_pixels;
            worst_link = std::max(worst_link, std::abs(z_mm - 1e3 * r.depth.at<float>(y, x)));
          } else {
            const double z_plane_mm = 1e3 * plane_offset / n_cam.dot(ray(cam.K, x, y));
            worst_plane = std::max(worst_plane, std::abs(z_mm - z_plane_mm));
          }
        }
      }
      CHECK(link_pixels == cv::countNonZero(mask));
      CHECK(link_pixels > 200);
      CHECK(worst_link <= half_step_mm);
      CHECK(worst_plane <= half_step_mm);
    }
  }
  // Back-projected with K, a link pixel's depth lands on that link's mesh.
  const StateFrame& frame0 = gt.frames[0];
  for (int c = 0; c < 2; ++c) {
    INFO("camera " << c);
    const PinholeCamera& cam = s.cameras[static_cast<std::size_t>(c)].camera;
    const cv::Mat depth = read_image(out, "depth", c, 0);
    const cv::Mat mask = read_image(out, "mask", c, 0);
    double worst = 0.0;
    int points = 0;
    for (int y = 0; y < depth.rows; y += 2) {
      for (int x = 0; x < depth.cols; x += 2) {
        const int label = mask.at<std::uint8_t>(y, x);
        if (label == 0) continue;
        const Vec3 r_cam = ray(cam.K, x, y);
        const Vec3 p_cam = 1e-4 * depth.at<std::uint16_t>(y, x) * r_cam;  // 0.1 mm per unit
        const Vec3 p_link = frame0.T_world_link[static_cast<std::size_t>(label - 1)].inverse() * (cam.T_cam_world.inverse() * p_cam);
        // A Z off by half a step moves the point by that times |ray| along the ray.
        worst = std::max(worst, 1e3 * mesh_distance(s.link_meshes[static_cast<std::size_t>(label - 1)], p_link) / r_cam.norm());
        ++points;
      }
    }
    CHECK(points > 50);
    CHECK(worst <= half_step_mm);
  }
}

TEST_CASE("synth depth noise: sigma on the background plane, edges and grazing pixels 0, reproducible for a seed", "[synth][depth]") {
  const Scenario exact = depth_piston(4, false);
  const Scenario noisy = depth_piston(4, true);  // the default noise model
  Scenario other_seed = noisy;
  other_seed.scene.seed += 1;
  Scenario no_depth = noisy;
  for (CameraSpec& c : no_depth.cameras) c.depth.enabled = false;
  const fs::path exact_dir = synthesize_to(exact, "noise_exact");
  const fs::path noisy_dir = synthesize_to(noisy, "noise_a");
  const fs::path again_dir = synthesize_to(noisy, "noise_b");
  const fs::path other_dir = synthesize_to(other_seed, "noise_other_seed");
  const fs::path plain_dir = synthesize_to(no_depth, "noise_no_depth");

  const DepthNoise& model = noisy.cameras[0].depth.noise;
  REQUIRE(model.enabled);
  REQUIRE(model.sigma_mm == 1.5);
  REQUIRE(model.reference_z_m == 0.5);
  REQUIRE(model.edge_px == 1);
  REQUIRE(model.grazing_deg == 75.0);

  // Camera 0 faces the background plane: one Z for all of it.
  const PinholeCamera& cam0 = noisy.cameras[0].camera;
  const synth::BackgroundPlane plane = synth::SceneRenderer(noisy).background_plane();
  const double plane_z_m = (cam0.T_cam_world * plane.point_world).z();
  const double expected_sigma_mm = 1.5 * std::pow(plane_z_m / 0.5, 2);
  std::vector<double> errors_mm;
  const StateFile gt = read_state_file(noisy_dir / "gt.json");
  render::Renderer renderer(160, 120);
  renderer.set_links(render::link_models(noisy.mechanism, noisy.link_meshes));
  render::RenderRequest req;
  req.color = false;
  req.normals = true;
  for (int f = 0; f < 4; ++f) {
    for (int c = 0; c < 2; ++c) {
      INFO("frame " << f << ", camera " << c);
      const PinholeCamera& cam = noisy.cameras[static_cast<std::size_t>(c)].camera;
      const cv::Mat z_exact = read_image(exact_dir, "depth", c, f);
      const cv::Mat z_noisy = read_image(noisy_dir, "depth", c, f);
      const cv::Mat mask = read_image(noisy_dir, "mask", c, f);
      const render::RenderOutput r = renderer.render(cam, gt.frames[static_cast<std::size_t>(f)].T_world_link, req);
      const Vec3 plane_normal_cam = cam.T_cam_world.linear() * plane.normal_world;
      int edge = 0, grazing = 0, edge_kept = 0, grazing_kept = 0, clear = 0, clear_dropped = 0;
      for (int y = 0; y < z_exact.rows; ++y) {
        for (int x = 0; x < z_exact.cols; ++x) {
          // The largest jump to a 4-neighbour, from the exact image (each value within 0.05 mm).
          double jump_mm = 0.0;
          for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
            const int u = x + dx, v = y + dy;
            if (u < 0 || v < 0 || u >= z_exact.cols || v >= z_exact.rows) continue;
            jump_mm = std::max(jump_mm, 0.1 * std::abs(z_exact.at<std::uint16_t>(y, x) - z_exact.at<std::uint16_t>(v, u)));
          }
          const cv::Vec3f n = r.normals.at<cv::Vec3f>(y, x);
          const Vec3 normal = r.ids.at<std::uint16_t>(y, x) > 0 ? Vec3(n[0], n[1], n[2]) : -plane_normal_cam;
          const double angle = grazing_angle_deg(normal, ray(cam.K, x, y));
          const bool zero = z_noisy.at<std::uint16_t>(y, x) == 0;
          if (jump_mm > 10.1) {
            ++edge;
            edge_kept += !zero;
          } else if (angle > 75.01) {
            ++grazing;
            grazing_kept += !zero;
          } else if (jump_mm < 9.9 && angle < 74.99) {
            ++clear;
            clear_dropped += zero;  // nothing but edges and grazing removes a pixel (dropout 0)
            if (c == 0 && mask.at<std::uint8_t>(y, x) == 0 && r.ids.at<std::uint16_t>(y, x) == 0 && !zero) {
              errors_mm.push_back(0.1 * (z_noisy.at<std::uint16_t>(y, x) - z_exact.at<std::uint16_t>(y, x)));
            }
          }
        }
      }
      CHECK(edge > 100);
      CHECK(edge_kept == 0);
      CHECK(grazing > 0);
      CHECK(grazing_kept == 0);
      CHECK(clear > 10000);
      CHECK(clear_dropped == 0);
    }
  }
  // About 60000 background pixels of camera 0: sigma is measured to 0.3 %.
  REQUIRE(errors_mm.size() > 40000);
  double sum = 0.0, sum2 = 0.0;
  for (double e : errors_mm) {
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / errors_mm.size();
  const double sigma = std::sqrt(sum2 / errors_mm.size() - mean * mean);
  INFO("plane Z " << plane_z_m << " m, sigma " << sigma << " mm, expected " << expected_sigma_mm << " mm");
  CHECK(sigma == Approx(expected_sigma_mm).epsilon(0.03));
  CHECK(std::abs(mean) < 0.02 * expected_sigma_mm);

  // The same seed gives the same files; another seed other noise; colour and masks do not see depth.
  CHECK(tree(noisy_dir) == tree(again_dir));
  for (int c = 0; c < 2; ++c) {
    for (int f = 0; f < 4; ++f) {
      const std::string name = frame_file(f);
      CHECK(bytes_of(noisy_dir / ("depth" + std::to_string(c)) / name) != bytes_of(other_dir / ("depth" + std::to_string(c)) / name));
      for (const char* folder : {"cam", "mask"}) {
        const fs::path rel = fs::path(folder + std::to_string(c)) / name;
        CHECK(bytes_of(noisy_dir / rel) == bytes_of(plain_dir / rel));
        CHECK(bytes_of(exact_dir / rel) == bytes_of(plain_dir / rel));
      }
    }
  }
  CHECK_FALSE(fs::exists(plain_dir / "depth0"));
  CHECK_FALSE(read_calib_yaml(plain_dir / "calib.yaml").cameras[0].depth.has_value());
}

TEST_CASE("with lens distortion the depth image takes the colour image's warp: nearest, 0 outside the ideal image", "[synth][depth]") {
  const Scenario ideal = depth_piston(1, false, 320, 240);
  Scenario lens = ideal;
  synth::SynthOverrides o;
  o.distortion = std::vector<double>{-0.45, 0.2, 0.001, -0.001, 0.0};
  synth::apply_overrides(lens, o);
  const fs::path ideal_dir = synthesize_to(ideal, "ideal");
  const fs::path lens_dir = synthesize_to(lens, "lens");
  const Mat3& K = lens.cameras[0].camera.K;
  const cv::Mat depth_ideal = read_image(ideal_dir, "depth", 0, 0), mask_ideal = read_image(ideal_dir, "mask", 0, 0);
  const cv::Mat depth_lens = read_image(lens_dir, "depth", 0, 0), mask_lens = read_image(lens_dir, "mask", 0, 0);
  // Where each recorded pixel looks in the ideal image: OpenCV's inverse of the lens model.
  std::vector<cv::Point2f> distorted, undistorted;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) distorted.emplace_back(static_cast<float>(x), static_cast<float>(y));
  cv::Mat Kcv;
  cv::eigen2cv(K, Kcv);
  cv::undistortPoints(distorted, undistorted, Kcv, cv::Mat(*o.distortion).reshape(1, 1), cv::noArray(), Kcv,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-6));
  int inside = 0, outside = 0, depth_wrong = 0, mask_wrong = 0, outside_measured = 0;
  for (int y = 0, i = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x, ++i) {
      const cv::Point2f p = undistorted[static_cast<std::size_t>(i)];
      const double fx = p.x - std::floor(p.x), fy = p.y - std::floor(p.y);
      if (std::abs(fx - 0.5) < 1e-3 || std::abs(fy - 0.5) < 1e-3) continue;  // nearest too close to call
      const int u = static_cast<int>(std::floor(p.x + 0.5f)), v = static_cast<int>(std::floor(p.y + 0.5f));
      if (u < 0 || v < 0 || u >= 320 || v >= 240) {
        ++outside;
        outside_measured += depth_lens.at<std::uint16_t>(y, x) != 0;
        continue;
      }
      ++inside;
      depth_wrong += depth_lens.at<std::uint16_t>(y, x) != depth_ideal.at<std::uint16_t>(v, u);
      mask_wrong += mask_lens.at<std::uint8_t>(y, x) != mask_ideal.at<std::uint8_t>(v, u);
    }
  }
  CHECK(inside > 50000);
  CHECK(outside > 1000);  // k1 = -0.45 shows beyond the ideal image's corners
  CHECK(depth_wrong == 0);
  CHECK(mask_wrong == 0);  // depth and mask share the warp: depth is registered to the image as written
  CHECK(outside_measured == 0);
}

TEST_CASE("synth depth: shards equal a single run, --force clears depth folders, --depth turns every camera on", "[synth][depth]") {
  Scenario s = depth_piston(5, true);
  synth::SynthOverrides dressing;
  dressing.background = Background::kClutter;
  dressing.distractors = 2;
  dressing.noise_sigma = 3.0;
  synth::apply_overrides(s, dressing);
  synth::SynthOptions single;
  single.out = scratch("single");
  synth::synthesize(s, single);
  const fs::path sharded = scratch("sharded");
  CHECK(test::synthesize_in_shards(s, sharded, 3) == std::vector<int>{2, 2, 1});
  const auto files = test::tree_without_manifests(single.out);
  CHECK(files == test::tree_without_manifests(sharded));
  CHECK(check_sequence_complete(sharded).manifests == 3);
  CHECK(files.count("depth1/000004.png") == 1);

  // Overwritten with --force by a sequence without depth: no depth folder is left behind.
  Scenario without = s;
  synth::SynthOverrides off;
  off.depth = false;
  synth::apply_overrides(without, off);
  for (const CameraSpec& c : without.cameras) CHECK_FALSE(c.depth.enabled);
  single.force = true;
  synth::synthesize(without, single);
  CHECK(fs::exists(single.out / "cam1/000004.png"));
  CHECK_FALSE(fs::exists(single.out / "depth0"));
  CHECK_FALSE(fs::exists(single.out / "depth1"));

  // --depth keeps a camera's own settings.
  Scenario own = load_scenario(kPiston);
  own.cameras[1].depth.scale_mm = 0.5;
  synth::SynthOverrides on;
  on.depth = true;
  synth::apply_overrides(own, on);
  CHECK(own.cameras[0].depth.enabled);
  CHECK(own.cameras[1].depth.enabled);
  CHECK(own.cameras[0].depth.scale_mm == 0.1);
  CHECK(own.cameras[1].depth.scale_mm == 0.5);
}
