#include <catch2/catch.hpp>

#include "tests/throws_bug.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "render/renderer.hpp"
#include "tests/scenes/test_scenes.hpp"

using namespace lct;
using namespace lct::render;
using namespace lct::render::test;

namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kSubpixelBits = 8;  // GL_SUBPIXEL_BITS of llvmpipe, checked in context_test.cpp

/// A camera looking at the world origin region from a tilted pose.
SE3 camera_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-0.3, 0.3);
  const Mat3 R = (Eigen::AngleAxisd(angle(rng), Vec3::UnitX()) *
                  Eigen::AngleAxisd(angle(rng), Vec3::UnitY()) *
                  Eigen::AngleAxisd(angle(rng), Vec3::UnitZ()))
                     .toRotationMatrix();
  return pose(R, Vec3(0.05, -0.02, 0.1));
}

std::vector<LinkModel> tracked_links(const std::vector<TriMesh>& meshes) {
  std::vector<LinkModel> links;
  for (const TriMesh& mesh : meshes) links.push_back({{mesh}, LinkRole::kTracked, {}});
  return links;
}

std::vector<RefItem> ref_items(const std::vector<TriMesh>& meshes,
                               const std::vector<SE3>& T_world_link, const SE3& T_cam_world) {
  std::vector<RefItem> items;
  for (std::size_t k = 0; k < meshes.size(); ++k) {
    items.push_back({&meshes[k], T_cam_world * T_world_link[k], static_cast<std::uint16_t>(k + 1)});
  }
  return items;
}

struct Comparison {
  int mismatches = 0;
  int compared_foreground = 0;
  int compared = 0;
};

Comparison compare_ids(const cv::Mat& ids, const RefImage& ref) {
  REQUIRE(ids.type() == CV_16UC1);
  REQUIRE(ids.size() == ref.ids.size());
  Comparison c;
  for (int y = 0; y < ids.rows; ++y) {
    for (int x = 0; x < ids.cols; ++x) {
      if (ref.uncertain.at<std::uint8_t>(y, x)) continue;
      ++c.compared;
      const std::uint16_t expected = ref.ids.at<std::uint16_t>(y, x);
      if (expected != 0) ++c.compared_foreground;
      if (ids.at<std::uint16_t>(y, x) != expected) ++c.mismatches;
    }
  }
  return c;
}

}  // namespace

TEST_CASE("link ids of a cube at random poses equal the cv::projectPoints reference", "[render]") {
  Renderer renderer(kWidth, kHeight);
  const std::vector<TriMesh> meshes{make_box({0.1f, 0.1f, 0.1f})};
  renderer.set_links(tracked_links(meshes));
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const PinholeCamera camera = make_camera(kWidth, kHeight, 520.0, 319.3, 241.7, camera_pose(rng));
    const SE3 T_cam_link =
        pose(random_rotation(rng), Vec3(std::uniform_real_distribution<double>(-0.1, 0.1)(rng),
                                        std::uniform_real_distribution<double>(-0.1, 0.1)(rng),
                                        std::uniform_real_distribution<double>(0.35, 0.8)(rng)));
    const std::vector<SE3> T_world_link{camera.T_cam_world.inverse() * T_cam_link};
    RenderRequest request;
    request.color = false;
    request.depth = false;
    const RenderOutput out = renderer.render(camera, T_world_link, request);
    const RefImage ref = reference_ids(ref_items(meshes, T_world_link, camera.T_cam_world),
                                       camera.K, kWidth, kHeight, kSubpixelBits);
    const Comparison c = compare_ids(out.ids, ref);
    INFO("trial " << trial << ": " << c.mismatches << " mismatches over " << c.compared
                  << " pixels, " << c.compared_foreground << " foreground");
    CHECK(c.mismatches == 0);
    CHECK(c.compared_foreground > 500);
    CHECK(cv::countNonZero(ref.depth_tie) == 0);
  }
}

TEST_CASE("link ids of a crank-like assembly seen by a stereo pair equal the reference",
          "[render]") {
  Renderer renderer(kWidth, kHeight);
  std::mt19937 rng(2024);
  // Meshes are uploaded once; every trial only changes poses and cameras.
  const Assembly first = random_assembly(rng, SE3::Identity(), 32);
  renderer.set_links(tracked_links(first.meshes));
  for (int trial = 0; trial < 6; ++trial) {
    const SE3 T_cam0_world = camera_pose(rng);
    const Assembly assembly = random_assembly(rng, T_cam0_world.inverse(), 32);
    // Camera 1: 12 cm to the right, verged slightly towards camera 0's axis.
    const SE3 T_cam1_cam0 =
        pose(Eigen::AngleAxisd(-0.12, Vec3::UnitY()).toRotationMatrix(), Vec3(-0.12, 0.0, 0.0));
    for (const SE3& T_cam_world : {T_cam0_world, SE3(T_cam1_cam0 * T_cam0_world)}) {
      const PinholeCamera camera = make_camera(kWidth, kHeight, 610.0, 322.45, 236.8, T_cam_world);
      RenderRequest request;
      request.color = false;
      const RenderOutput out = renderer.render(camera, assembly.T_world_link, request);
      const RefImage ref =
          reference_ids(ref_items(assembly.meshes, assembly.T_world_link, camera.T_cam_world),
                        camera.K, kWidth, kHeight, kSubpixelBits);
      const Comparison c = compare_ids(out.ids, ref);
      INFO("trial " << trial << ": " << c.mismatches << " mismatches over " << c.compared
                    << " pixels, " << c.compared_foreground << " foreground, "
                    << num_triangles(assembly) << " triangles");
      CHECK(c.mismatches == 0);
      CHECK(c.compared_foreground > 2000);
      // The links do not interpenetrate: no pixel is left out for a depth tie.
      CHECK(cv::countNonZero(ref.depth_tie) == 0);
    }
  }
}

TEST_CASE("a half-pixel principal point shift makes the reference comparison fail", "[render]") {
  Renderer renderer(kWidth, kHeight);
  std::mt19937 rng(7);
  const Assembly assembly = random_assembly(rng, SE3::Identity(), 32);
  renderer.set_links(tracked_links(assembly.meshes));
  const PinholeCamera camera = make_camera(kWidth, kHeight, 600.0, 320.0, 240.0, SE3::Identity());
  RenderRequest request;
  request.color = false;
  const RenderOutput out = renderer.render(camera, assembly.T_world_link, request);
  const auto items = ref_items(assembly.meshes, assembly.T_world_link, camera.T_cam_world);

  const RefImage exact = reference_ids(items, camera.K, kWidth, kHeight, kSubpixelBits);
  CHECK(compare_ids(out.ids, exact).mismatches == 0);
  for (int axis = 0; axis < 2; ++axis) {
    Mat3 K_shifted = camera.K;
    K_shifted(axis, 2) += 0.5;
    const RefImage shifted = reference_ids(items, K_shifted, kWidth, kHeight, kSubpixelBits);
    const Comparison c = compare_ids(out.ids, shifted);
    INFO("shift along " << (axis == 0 ? "x" : "y") << ": " << c.mismatches << " mismatches");
    // Every silhouette edge not parallel to the shift moves by half a pixel.
    CHECK(c.mismatches > 100);
  }
}

TEST_CASE("depth is the analytic camera-frame Z of a plane", "[render]") {
  Renderer renderer(kWidth, kHeight);
  const std::vector<TriMesh> meshes{make_square(20.0f)};
  renderer.set_links(tracked_links(meshes));
  const PinholeCamera camera = make_camera(kWidth, kHeight, 500.0, 318.0, 243.0, SE3::Identity());
  // Plane through (0.1, -0.05, 1.5) with a normal tilted 35° and 20°.
  const Mat3 R = (Eigen::AngleAxisd(0.6, Vec3::UnitY()) * Eigen::AngleAxisd(-0.35, Vec3::UnitX()))
                     .toRotationMatrix();
  const SE3 T_cam_plane = pose(R, Vec3(0.1, -0.05, 1.5));
  const RenderOutput out = renderer.render(camera, {T_cam_plane}, {});
  REQUIRE(out.depth.type() == CV_32FC1);
  const Vec3 n = R.col(2);
  const double d0 = n.dot(T_cam_plane.translation());
  const Mat3 K_inv = camera.K.inverse();
  double worst = 0.0;
  int covered = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (out.ids.at<std::uint16_t>(y, x) != 1) continue;
      ++covered;
      const Vec3 ray = K_inv * Vec3(x, y, 1.0);  // z = 1
      const double z_true = d0 / n.dot(ray);
      worst = std::max(worst, std::abs(out.depth.at<float>(y, x) - z_true) / z_true);
    }
  }
  INFO("worst relative depth error " << worst);
  CHECK(covered == kWidth * kHeight);
  CHECK(worst < 1e-5);
}

TEST_CASE("link-local points map back onto their own pixel centre", "[render]") {
  Renderer renderer(kWidth, kHeight);
  std::mt19937 rng(99);
  const SE3 T_cam_world = camera_pose(rng);
  const Assembly assembly = random_assembly(rng, T_cam_world.inverse(), 24);
  renderer.set_links(tracked_links(assembly.meshes));
  const PinholeCamera camera = make_camera(kWidth, kHeight, 580.0, 321.0, 239.5, T_cam_world);
  RenderRequest request;
  request.points = true;
  request.normals = true;
  const RenderOutput out = renderer.render(camera, assembly.T_world_link, request);
  REQUIRE(out.points.type() == CV_32FC3);
  double worst_px = 0.0;
  double worst_depth = 0.0;
  int count = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const int id = out.ids.at<std::uint16_t>(y, x);
      const cv::Vec3f p = out.points.at<cv::Vec3f>(y, x);
      if (id == 0) {
        CHECK(p == cv::Vec3f(0, 0, 0));
        continue;
      }
      ++count;
      const Vec3 p_world = assembly.T_world_link[id - 1] * Vec3(p[0], p[1], p[2]);
      const Eigen::Vector2d pixel = camera.project(p_world);
      worst_px = std::max(worst_px, (pixel - Eigen::Vector2d(x, y)).norm());
      const double z = camera.to_camera(p_world).z();
      worst_depth = std::max(worst_depth, std::abs(out.depth.at<float>(y, x) - z) / z);
      const cv::Vec3f n = out.normals.at<cv::Vec3f>(y, x);
      REQUIRE(std::abs(cv::norm(n) - 1.0) < 1e-4);
    }
  }
  INFO(count << " pixels, worst reprojection " << worst_px << " px, worst depth "
             << worst_depth);
  CHECK(count > 2000);
  CHECK(worst_px < 0.01);
  CHECK(worst_depth < 1e-5);
}

TEST_CASE("ids at chosen pixels, zero outside, an occluded link does not show", "[render]") {
  Renderer renderer(kWidth, kHeight);
  // Link 0: a 10 cm square facing the camera at 0.95 m, below the optical
  // axis (y down). Link 1: a 5 cm cube behind it inside its viewing cone.
  const std::vector<TriMesh> meshes{make_square(0.1f), make_box({0.05f, 0.05f, 0.05f})};
  renderer.set_links(tracked_links(meshes));
  const PinholeCamera camera = make_camera(kWidth, kHeight, 500.0, 320.0, 240.0, SE3::Identity());
  const std::vector<SE3> T_world_link{pose(Mat3::Identity(), Vec3(0.0, 0.2, 0.95)),
                                      pose(Mat3::Identity(), Vec3(0.0, 0.2 * 1.3 / 0.95, 1.3))};
  RenderRequest request;
  request.normals = true;
  const RenderOutput out = renderer.render(camera, T_world_link, request);
  // The square spans u in 320 ± 500·0.05/0.95 = [293.68, 346.32] and v in
  // 240 + 500·(0.2 ± 0.05)/0.95 = [318.95, 371.58]: pixels 294..346 × 319..371.
  CHECK(out.ids.at<std::uint16_t>(345, 320) == 1);
  CHECK(out.ids.at<std::uint16_t>(319, 294) == 1);
  CHECK(out.ids.at<std::uint16_t>(371, 346) == 1);
  CHECK(out.ids.at<std::uint16_t>(318, 320) == 0);
  CHECK(out.ids.at<std::uint16_t>(345, 293) == 0);
  CHECK(out.ids.at<std::uint16_t>(345, 347) == 0);
  CHECK(out.ids.at<std::uint16_t>(372, 320) == 0);
  CHECK(out.ids.at<std::uint16_t>(240, 320) == 0);  // optical axis: nothing there
  CHECK(out.depth.at<float>(240, 320) == 0.0f);
  CHECK(out.depth.at<float>(345, 320) == Approx(0.95).epsilon(1e-6));
  // Against a vertical flip: the upper part of the image is empty.
  CHECK(cv::countNonZero(out.ids(cv::Rect(0, 0, kWidth, 300))) == 0);
  CHECK(cv::countNonZero(out.ids == 1) == 53 * 53);
  CHECK(cv::countNonZero(out.ids == 2) == 0);
  // Headlight on a face towards the camera: ambient + diffuse = 1, so the
  // colour is the sRGB encoding of the base colour 0.8.
  const double srgb = 1.055 * std::pow(0.8, 1.0 / 2.4) - 0.055;
  const cv::Vec3b c = out.color.at<cv::Vec3b>(345, 320);
  for (int ch = 0; ch < 3; ++ch) CHECK(std::abs(c[ch] - 255.0 * srgb) <= 1.0);
  const cv::Vec3f n = out.normals.at<cv::Vec3f>(345, 320);
  CHECK(n[2] == Approx(-1.0f).margin(1e-6));
  CHECK(out.color.at<cv::Vec3b>(10, 10) == cv::Vec3b(0, 0, 0));
}

TEST_CASE("static occluder links hide what is behind them and can leave the ids", "[render]") {
  Renderer renderer(kWidth, kHeight);
  // Link 0 occluder (big plate at 0.8 m, left half of the view), link 1
  // tracked cube behind it straddling the plate's edge, link 2 hidden.
  TriMesh plate = make_box({0.4f, 0.6f, 0.01f});
  std::vector<LinkModel> links{{{plate}, LinkRole::kStaticOccluder, {}},
                               {{make_box({0.2f, 0.2f, 0.2f})}, LinkRole::kTracked, {}},
                               {{make_box({0.1f, 0.1f, 0.1f})}, LinkRole::kHidden, {}}};
  renderer.set_links(links);
  const PinholeCamera camera = make_camera(kWidth, kHeight, 500.0, 320.0, 240.0, SE3::Identity());
  const std::vector<SE3> T_world_link{pose(Mat3::Identity(), Vec3(-0.2, 0.0, 0.8)),
                                      pose(Mat3::Identity(), Vec3(0.0, 0.0, 1.5)),
                                      pose(Mat3::Identity(), Vec3(0.0, -0.3, 1.0))};
  RenderRequest all;
  all.points = true;
  const RenderOutput synth = renderer.render(camera, T_world_link, all);
  RenderRequest tracker = all;
  tracker.tracked_ids_only = true;
  const RenderOutput track = renderer.render(camera, T_world_link, tracker);

  // Left of the plate's right edge (u < 320) the plate covers the cube.
  CHECK(synth.ids.at<std::uint16_t>(240, 300) == 1);
  CHECK(track.ids.at<std::uint16_t>(240, 300) == 0);
  CHECK(track.depth.at<float>(240, 300) == Approx(0.795).epsilon(1e-6));
  CHECK(track.points.at<cv::Vec3f>(240, 300) == cv::Vec3f(0, 0, 0));
  CHECK(synth.points.at<cv::Vec3f>(240, 300)[2] == Approx(-0.005f).margin(1e-6));
  // Right of it the cube shows in both.
  CHECK(synth.ids.at<std::uint16_t>(240, 340) == 2);
  CHECK(track.ids.at<std::uint16_t>(240, 340) == 2);
  CHECK(track.depth.at<float>(240, 340) == Approx(1.4).epsilon(1e-6));
  // Tracker ids hold the tracked link only; the hidden link is never drawn.
  CHECK(cv::countNonZero(track.ids == 1) == 0);
  CHECK(cv::countNonZero(track.ids == 2) > 1000);
  CHECK(cv::countNonZero(synth.ids == 1) > 1000);
  CHECK(cv::countNonZero(synth.ids == 3) == 0);
  const int v_hidden = static_cast<int>(std::lround(240.0 - 500.0 * 0.3 / 0.95));
  CHECK(synth.depth.at<float>(v_hidden, 330) == 0.0f);
  // Colour is the same in both modes: ids only change what is labelled.
  CHECK(cv::norm(synth.color, track.color, cv::NORM_INF) == 0.0);

  // Without the untracked links the cube shows behind the plate too, and
  // equals a render of a renderer that holds the cube alone.
  RenderRequest alone = all;
  alone.draw_untracked_links = false;
  const RenderOutput cube = renderer.render(camera, T_world_link, alone);
  CHECK(cube.draws == 1);
  CHECK(cube.ids.at<std::uint16_t>(240, 300) == 2);
  CHECK(cube.depth.at<float>(240, 300) == Approx(1.4).epsilon(1e-6));
  Renderer cube_only(kWidth, kHeight);
  cube_only.set_links({{{}, LinkRole::kHidden, {}}, links[1], {{}, LinkRole::kHidden, {}}});
  const RenderOutput reference = cube_only.render(camera, T_world_link, all);
  CHECK(cv::norm(cube.ids, reference.ids, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(cube.depth, reference.depth, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(cube.points, reference.points, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(cube.color, reference.color, cv::NORM_INF) == 0.0);

  // only_link draws that link as the renderer holding it alone does (the
  // BOP export's silhouettes), whatever its role; static meshes are left out.
  RenderRequest only = all;
  only.only_link = 1;
  const int wall = renderer.add_static_mesh(make_square(6.0f), SE3(Eigen::Translation3d(0, 0, 0.5)), 7);
  const RenderOutput one = renderer.render(camera, T_world_link, only);
  CHECK(one.draws == 1);
  CHECK(cv::norm(one.ids, reference.ids, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(one.depth, reference.depth, cv::NORM_INF) == 0.0);
  only.only_link = 0;  // the plate, a static occluder, alone
  const RenderOutput plate_alone = renderer.render(camera, T_world_link, only);
  CHECK(plate_alone.draws == 1);
  CHECK(cv::countNonZero(plate_alone.ids == 2) == 0);
  CHECK(cv::countNonZero(plate_alone.ids == 1) > 0);
  renderer.set_static_mesh_visible(wall, false);
}

TEST_CASE("static meshes: labels, poses, visibility and texture orientation", "[render]") {
  Renderer renderer(kWidth, kHeight);
  renderer.set_links(tracked_links({make_box({0.1f, 0.1f, 0.1f})}));
  // A 6 m wall 2 m in front of the camera, textured red on top, green below.
  // Square vertices (-s,-s), (s,-s), (s,s), (-s,s) in camera x/y (y down):
  // uv (0,0) at the top-left (-s,-s).
  TriMesh wall = make_square(6.0f);
  wall.base_color = Eigen::Vector3f::Ones();  // the texture's colours as they are
  wall.texcoords = {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}};
  cv::Mat texture(64, 64, CV_8UC3, cv::Scalar(0, 255, 0));
  texture(cv::Rect(0, 0, 64, 32)).setTo(cv::Scalar(0, 0, 255));
  const int handle =
      renderer.add_static_mesh(wall, pose(Mat3::Identity(), Vec3(0.0, 0.0, 2.0)), 9, texture);
  const PinholeCamera camera = make_camera(kWidth, kHeight, 300.0, 320.0, 240.0, SE3::Identity());
  const std::vector<SE3> T_world_link{pose(Mat3::Identity(), Vec3(0.0, 0.0, 1.0))};
  RenderRequest request;
  request.lighting.ambient = 1.0;
  request.lighting.intensity = 0.0;
  const RenderOutput out = renderer.render(camera, T_world_link, request);
  CHECK(out.ids.at<std::uint16_t>(240, 320) == 1);
  CHECK(out.ids.at<std::uint16_t>(20, 20) == 9);
  CHECK(out.depth.at<float>(20, 20) == Approx(2.0).epsilon(1e-6));
  const cv::Vec3b top = out.color.at<cv::Vec3b>(60, 320);
  const cv::Vec3b bottom = out.color.at<cv::Vec3b>(420, 320);
  CHECK(top == cv::Vec3b(0, 0, 255));
  CHECK(bottom == cv::Vec3b(0, 255, 0));

  RenderRequest tracker = request;
  tracker.tracked_ids_only = true;
  const RenderOutput tracked = renderer.render(camera, T_world_link, tracker);
  CHECK(tracked.ids.at<std::uint16_t>(20, 20) == 0);
  CHECK(tracked.depth.at<float>(20, 20) == Approx(2.0).epsilon(1e-6));

  // Moved 2 m to the right (left edge at u = 170): the left of the view is empty.
  renderer.set_static_mesh_pose(handle, pose(Mat3::Identity(), Vec3(2.0, 0.0, 2.0)));
  const RenderOutput moved = renderer.render(camera, T_world_link, request);
  CHECK(moved.ids.at<std::uint16_t>(240, 20) == 0);
  CHECK(moved.ids.at<std::uint16_t>(240, 620) == 9);
  renderer.set_static_mesh_visible(handle, false);
  const RenderOutput hidden = renderer.render(camera, T_world_link, request);
  CHECK(cv::countNonZero(hidden.ids == 9) == 0);
  CHECK_THROWS_BUG(renderer.set_static_mesh_pose(handle + 1, SE3::Identity()));
}

TEST_CASE("a region of interest render equals the crop of the full render", "[render]") {
  Renderer renderer(kWidth, kHeight);
  std::mt19937 rng(5);
  const SE3 T_cam_world = camera_pose(rng);
  const Assembly assembly = random_assembly(rng, T_cam_world.inverse(), 32);
  renderer.set_links(tracked_links(assembly.meshes));
  const PinholeCamera camera = make_camera(kWidth, kHeight, 600.0, 320.5, 239.5, T_cam_world);
  RenderRequest request;
  request.points = true;
  request.normals = true;
  const RenderOutput full = renderer.render(camera, assembly.T_world_link, request);
  for (const cv::Rect roi : {cv::Rect(0, 0, 640, 480), cv::Rect(100, 50, 320, 240),
                             cv::Rect(1, 3, 17, 400), cv::Rect(333, 201, 307, 279)}) {
    RenderRequest sub = request;
    sub.roi = roi;
    // The same depth range as the full render, so depth-buffer ties resolve alike.
    sub.znear = full.znear;
    sub.zfar = full.zfar;
    const RenderOutput part = renderer.render(camera, assembly.T_world_link, sub);
    INFO("roi " << roi);
    CHECK(part.roi == roi);
    REQUIRE(part.ids.size() == roi.size());
    // Coverage does not depend on the window offset: ids are bit-exact.
    CHECK(cv::norm(part.ids, full.ids(roi), cv::NORM_INF) == 0.0);
    // llvmpipe interpolates attributes from plane equations relative to the
    // window origin, so float buffers agree to float rounding, not bit for
    // bit: depth to 1e-5 relative (its accuracy target), points to 1e-5 m,
    // normals (screen-space derivatives on flat-shaded meshes) to 1e-3, and
    // colour to one 8-bit step.
    cv::Mat depth_error = cv::abs(part.depth - full.depth(roi));
    CHECK(cv::countNonZero(depth_error > 1e-5 * full.depth(roi)) == 0);
    CHECK(cv::norm(part.points, full.points(roi), cv::NORM_INF) < 1e-5);
    CHECK(cv::norm(part.normals, full.normals(roi), cv::NORM_INF) < 1e-3);
    CHECK(cv::norm(part.color, full.color(roi), cv::NORM_INF) <= 1.0);
    // Background and foreground agree exactly where the depth is zero.
    CHECK(cv::countNonZero((part.depth == 0) != (full.depth(roi) == 0)) == 0);
  }
  RenderRequest outside = request;
  outside.roi = cv::Rect(600, 400, 50, 50);
  CHECK_THROWS_AS(renderer.render(camera, assembly.T_world_link, outside), InputError);
}

TEST_CASE("bad render input is rejected with a clear error", "[render]") {
  Renderer renderer(320, 240);
  renderer.set_links(tracked_links({make_box({0.1f, 0.1f, 0.1f})}));
  const PinholeCamera small = make_camera(320, 240, 300.0, 160.0, 120.0, SE3::Identity());
  const std::vector<SE3> one{pose(Mat3::Identity(), Vec3(0, 0, 1))};
  CHECK_THROWS_BUG(renderer.render(small, {}, {}));
  const PinholeCamera big = make_camera(640, 480, 300.0, 320.0, 240.0, SE3::Identity());
  CHECK_THROWS_WITH(renderer.render(big, one, {}), Catch::Contains("context size"));
  PinholeCamera bad_k = small;
  bad_k.K(0, 0) = 0.0;
  CHECK_THROWS_AS(renderer.render(bad_k, one, {}), InputError);
  TriMesh broken = make_box({0.1f, 0.1f, 0.1f});
  broken.indices.back() = 1000;
  CHECK_THROWS_WITH(renderer.set_links(tracked_links({broken})), Catch::Contains("index 1000"));
  CHECK(renderer.num_links() == 1);  // a rejected upload leaves the old meshes
}

namespace {

/// 8-bit sRGB of a linear value in [0, 1] (the shader's encoding).
double srgb8(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);
  return 255.0 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
}

/// Linear value of an 8-bit sRGB level (GL_SRGB8's decoding).
double linear_of(int level) {
  const double c = level / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

}  // namespace

TEST_CASE("textured link meshes: texture regions where their texcoords put them, albedo = factor x texture", "[render]") {
  // A 1 m square link 2 m in front of the camera (150 px wide at f = 300),
  // uv (0,0) at its top-left, textured with 2x2 regions of distinct colours
  // (an 8x8 texture of 4x4-texel blocks: linear filtering gives a block's
  // own colour at its centre).
  TriMesh square = make_square(1.0f);
  square.texcoords = {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}};
  cv::Mat regions(2, 2, CV_8UC3);
  regions.at<cv::Vec3b>(0, 0) = {30, 60, 200};   // BGR, top-left
  regions.at<cv::Vec3b>(0, 1) = {10, 220, 40};   // top-right
  regions.at<cv::Vec3b>(1, 0) = {240, 90, 20};   // bottom-left
  regions.at<cv::Vec3b>(1, 1) = {128, 128, 128};  // bottom-right
  cv::Mat texture;
  cv::resize(regions, texture, cv::Size(8, 8), 0, 0, cv::INTER_NEAREST);
  const PinholeCamera camera = make_camera(kWidth, kHeight, 300.0, 320.0, 240.0, SE3::Identity());
  const std::vector<SE3> T_world_link{pose(Mat3::Identity(), Vec3(0.0, 0.0, 2.0))};
  RenderRequest request;
  request.lighting.ambient = 1.0;
  request.lighting.intensity = 0.0;
  // Region (row, col) -> the centre of its image quadrant.
  const auto centre = [](int row, int col) { return cv::Point(320 - 37 + 75 * col, 240 - 37 + 75 * row); };
  for (const Eigen::Vector3f& factor : {Eigen::Vector3f(1.0f, 1.0f, 1.0f), Eigen::Vector3f(0.5f, 1.0f, 0.25f)}) {
    INFO("factor " << factor.transpose());
    square.base_color = factor;
    LinkModel link;
    link.meshes = {square};
    link.textures = {texture};
    Renderer renderer(kWidth, kHeight);
    renderer.set_links({link});
    const RenderOutput out = renderer.render(camera, T_world_link, request);
    for (int row = 0; row < 2; ++row) {
      for (int col = 0; col < 2; ++col) {
        const cv::Vec3b texel = regions.at<cv::Vec3b>(row, col);
        const cv::Vec3b got = out.color.at<cv::Vec3b>(centre(row, col));
        CHECK(out.ids.at<std::uint16_t>(centre(row, col)) == 1);
        for (int c = 0; c < 3; ++c) {
          // BGR channel c is RGB component 2 - c of the factor.
          const double expected = srgb8(factor[2 - c] * linear_of(texel[c]));
          INFO("region " << row << "," << col << " channel " << c);
          CHECK(std::abs(got[c] - expected) <= 2.0);
        }
      }
    }
    // With the factor 1, a texel comes back as itself (sRGB round trip).
    if (factor == Eigen::Vector3f::Ones()) {
      for (int c = 0; c < 3; ++c) CHECK(std::abs(out.color.at<cv::Vec3b>(centre(0, 0))[c] - regions.at<cv::Vec3b>(0, 0)[c]) <= 2);
    }
  }

  // The untextured path is unchanged: a flat base colour.
  square.base_color = {0.5f, 0.5f, 0.5f};
  Renderer plain(kWidth, kHeight);
  plain.set_links(tracked_links({square}));
  const cv::Vec3b grey = plain.render(camera, T_world_link, request).color.at<cv::Vec3b>(centre(0, 0));
  CHECK(std::abs(grey[1] - srgb8(0.5)) <= 1.0);

  // Malformed textures are InputErrors.
  LinkModel bad;
  bad.meshes = {square};
  bad.textures = {texture, texture};
  CHECK_THROWS_AS(plain.set_links({bad}), InputError);
  bad.textures = {texture};
  bad.meshes[0].texcoords.clear();
  CHECK_THROWS_AS(plain.set_links({bad}), InputError);
  bad.meshes = {square};
  bad.textures = {cv::Mat(2, 2, CV_8UC1, cv::Scalar(0))};
  CHECK_THROWS_AS(plain.set_links({bad}), InputError);
}
