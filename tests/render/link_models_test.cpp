#include "render/link_models.hpp"

#include <catch2/catch.hpp>

#include "tests/throws_bug.hpp"

#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "tests/scenes/test_scenes.hpp"

using namespace lct;
using namespace lct::render;
using namespace lct::render::test;
using Catch::Matchers::Contains;

namespace {

/// Four links in a row: tracked, static occluder, hidden, tracked.
Mechanism four_links() {
  Mechanism m;
  m.name = "row";
  const LinkRole roles[] = {LinkRole::kTracked, LinkRole::kStaticOccluder, LinkRole::kHidden, LinkRole::kTracked};
  for (int k = 0; k < 4; ++k) {
    Link link;
    link.name = "link" + std::to_string(k);
    link.parent = k - 1;
    link.role = roles[k];
    m.links.push_back(link);
  }
  return m;
}

}  // namespace

TEST_CASE("link_models copies every role and gives hidden links and empty meshes no mesh", "[render]") {
  const Mechanism m = four_links();
  const std::vector<TriMesh> meshes{make_box({0.02f, 0.02f, 0.02f}), make_cylinder(0.01f, 0.03f, 12),
                                    make_box({0.01f, 0.01f, 0.01f}), TriMesh{}};
  const std::vector<LinkModel> models = link_models(m, meshes);
  REQUIRE(models.size() == 4);
  for (std::size_t k = 0; k < 4; ++k) CHECK(models[k].role == m.links[k].role);
  REQUIRE(models[0].meshes.size() == 1);
  REQUIRE(models[1].meshes.size() == 1);
  CHECK(models[2].meshes.empty());  // hidden
  CHECK(models[3].meshes.empty());  // empty mesh
  CHECK(models[0].meshes[0].indices == meshes[0].indices);
  CHECK(models[0].meshes[0].positions == meshes[0].positions);
  CHECK(models[1].meshes[0].num_triangles() == meshes[1].num_triangles());
}

TEST_CASE("link_models wants one mesh per link", "[render]") {
  const Mechanism m = four_links();
  CHECK_THROWS_BUG(link_models(m, std::vector<TriMesh>(3)));
  CHECK_THROWS_WITH(link_models(m, std::vector<TriMesh>(5)),
                    Contains("one mesh per link of mechanism 'row' (4), got 5"));
}

TEST_CASE("a hidden link renders the same with or without its mesh", "[render]") {
  // The rule of link_models leaves the images unchanged: the renderer never draws a hidden link.
  const Mechanism m = four_links();
  const std::vector<TriMesh> meshes(4, make_box({0.04f, 0.04f, 0.04f}));
  std::vector<LinkModel> with_hidden_mesh = link_models(m, meshes);
  with_hidden_mesh[2].meshes = {meshes[2]};
  const std::vector<SE3> T_world_link{pose(Mat3::Identity(), Vec3(-0.06, 0.0, 0.0)),
                                      pose(Mat3::Identity(), Vec3(0.06, 0.0, 0.0)),
                                      pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.0)),
                                      pose(Mat3::Identity(), Vec3(0.0, 0.06, 0.0))};
  const PinholeCamera camera = make_camera(160, 120, 150.0, 79.5, 59.5, pose(Mat3::Identity(), Vec3(0, 0, 0.4)));
  Renderer renderer(160, 120);
  renderer.set_links(link_models(m, meshes));
  const RenderOutput a = renderer.render(camera, T_world_link);
  renderer.set_links(with_hidden_mesh);
  const RenderOutput b = renderer.render(camera, T_world_link);
  CHECK(cv::countNonZero(a.ids == 3) == 0);
  CHECK(cv::countNonZero(a.ids == 1) > 100);
  CHECK(cv::countNonZero(a.ids == 2) > 100);
  CHECK(cv::countNonZero(a.ids == 4) > 100);
  CHECK(cv::norm(a.ids, b.ids, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(a.color, b.color, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(a.depth, b.depth, cv::NORM_INF) == 0.0);
}
