// render/mesh_simplify: vertex clustering keeps a dense mesh's silhouette
// at the resolution it is drawn at, with a fraction of its triangles.
#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/core.hpp>

#include "render/mesh_simplify.hpp"
#include "render/renderer.hpp"
#include "tests/scenes/test_scenes.hpp"

namespace lct::render {
namespace {

using test::make_camera;
using test::pose;

/// A UV sphere of `rings` x `segments` quads (two triangles each), outward
/// winding: about as dense as a laser scan at rings = 150.
TriMesh uv_sphere(float radius, int rings, int segments) {
  TriMesh m;
  for (int i = 0; i <= rings; ++i) {
    const float th = static_cast<float>(M_PI) * i / rings;
    for (int j = 0; j < segments; ++j) {
      const float ph = 2.0f * static_cast<float>(M_PI) * j / segments;
      m.positions.emplace_back(radius * std::sin(th) * std::cos(ph), radius * std::sin(th) * std::sin(ph),
                               radius * std::cos(th));
    }
  }
  const auto at = [segments](int i, int j) { return static_cast<std::uint32_t>(i * segments + (j % segments)); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

TEST_CASE("vertex clustering keeps a dense mesh's silhouette at a pixel's cell with a fifth of its triangles",
          "[render][simplify]") {
  const float radius = 0.04f;
  const TriMesh dense = uv_sphere(radius, 150, 300);  // 90k triangles
  // A camera 0.5 m away with f = 150 px (the tracker's 4x smaller views of
  // a 640x480 camera): a pixel is 3.3 mm there; cells of one pixel.
  const double f = 150.0, z = 0.5;
  const float cell = static_cast<float>(z / f);
  const TriMesh coarse = cluster_vertices(dense, cell);
  CHECK(coarse.num_triangles() * 5 < dense.num_triangles());
  CHECK(coarse.num_triangles() > 100);
  CHECK(coarse.normals.empty());
  CHECK(coarse.base_color == dense.base_color);
  // Each vertex is the mean of its cell's: within a cell's diagonal of the surface.
  for (const Eigen::Vector3f& p : coarse.positions) CHECK(std::abs(p.norm() - radius) < cell * std::sqrt(3.0f));
  for (std::uint32_t i : coarse.indices) REQUIRE(i < coarse.positions.size());

  Renderer renderer(160, 120);
  const PinholeCamera camera = make_camera(160, 120, f, 79.5, 59.5, SE3::Identity());
  RenderRequest request;
  request.color = false;
  request.depth = false;
  const SE3 at = pose(Mat3::Identity(), Vec3(0.01, -0.005, z));
  renderer.set_links({{{dense}, LinkRole::kTracked, {}}});
  const cv::Mat a = renderer.render(camera, {at}, request).ids.clone();
  renderer.set_links({{{coarse}, LinkRole::kTracked, {}}});
  const cv::Mat b = renderer.render(camera, {at}, request).ids.clone();
  const int area = cv::countNonZero(a);
  const double expected = M_PI * std::pow(f * radius / z, 2);  // ~ a disc of 12 px radius
  CHECK(area == Approx(expected).epsilon(0.05));
  // The silhouettes differ at their rim only: fewer pixels than the rim has.
  const int rim = static_cast<int>(std::ceil(2.0 * M_PI * f * radius / z));
  cv::Mat diff;
  cv::bitwise_xor(a > 0, b > 0, diff);
  CHECK(cv::countNonZero(diff) < rim / 2);
  CHECK(std::abs(cv::countNonZero(b) - area) < 0.03 * area);
}

TEST_CASE("vertex clustering leaves a mesh alone without a cell, or with a bad index", "[render][simplify]") {
  const TriMesh m = uv_sphere(0.04f, 10, 20);
  for (float cell : {0.0f, -1.0f, std::nanf("")}) {
    const TriMesh same = cluster_vertices(m, cell);
    CHECK(same.positions == m.positions);
    CHECK(same.indices == m.indices);
  }
  TriMesh bad = m;
  bad.indices.back() = static_cast<std::uint32_t>(bad.positions.size());
  CHECK(cluster_vertices(bad, 0.01f).indices == bad.indices);
  // A cell larger than the mesh: one cluster, no triangle left.
  CHECK(cluster_vertices(m, 1.0f).indices.empty());
}

}  // namespace
}  // namespace lct::render
