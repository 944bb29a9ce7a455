#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "render/link_models.hpp"
#include "render/renderer.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/mechanism_io.hpp"
#include "tests/scenes/test_scenes.hpp"

using namespace lct;
using namespace lct::render;
using namespace lct::render::test;

TEST_CASE("a textured glTF link of a mechanism file renders its texture regions, factor x texture", "[render]") {
  // A 1 m quad in its link's z = 0 plane, the texture's top row at link +y,
  // written as a .glb (texcoords, embedded PNG, factor) and loaded through a
  // mechanism file: 2x2 regions of distinct colours (8x8 texels, so that
  // linear filtering gives a region's own colour at its centre).
  const std::filesystem::path dir = std::filesystem::path(LCTRACK_TEST_TMP) / "render_textured_gltf";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  TriMesh quad;
  quad.positions = {{-0.5f, 0.5f, 0}, {0.5f, 0.5f, 0}, {0.5f, -0.5f, 0}, {-0.5f, -0.5f, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  quad.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  quad.base_color = {0.25f, 1.0f, 0.5f};  // RGB factor
  compute_vertex_normals(quad);
  cv::Mat regions(2, 2, CV_8UC3);
  regions.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  regions.at<cv::Vec3b>(0, 1) = {0, 255, 0};
  regions.at<cv::Vec3b>(1, 0) = {255, 0, 0};
  regions.at<cv::Vec3b>(1, 1) = {200, 200, 200};
  cv::Mat texture;
  cv::resize(regions, texture, cv::Size(8, 8), 0, 0, cv::INTER_NEAREST);
  save_mesh_glb(quad, dir / "quad.glb", texture);
  std::ofstream(dir / "mech.json") << R"({"format": "lctrack-mechanism/1", "name": "plate",
    "links": [{"name": "plate", "mesh": "quad.glb", "role": "tracked"}]})";
  const MechanismModel model = load_mechanism(dir / "mech.json");

  Renderer renderer(640, 480);
  renderer.set_links(link_models(model.mechanism, model.link_meshes, model.link_textures));
  // Camera at the origin looking along +z; the link 2 m ahead turned so that
  // its +y (the texture's top) is the image's top and its face looks back at
  // the camera: 150 px wide at f = 300, region centres 37.5 px off the middle.
  const PinholeCamera camera = make_camera(640, 480, 300.0, 320.0, 240.0, SE3::Identity());
  Mat3 flip = Mat3::Identity();
  flip(1, 1) = -1.0;  // link y up = camera y down
  flip(2, 2) = -1.0;  // keep it a rotation
  RenderRequest request;
  request.lighting.ambient = 1.0;
  request.lighting.intensity = 0.0;
  const RenderOutput out = renderer.render(camera, {pose(flip, Vec3(0.0, 0.0, 2.0))}, request);
  const auto srgb8 = [](double c) {
    c = std::clamp(c, 0.0, 1.0);
    return 255.0 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
  };
  const auto linear = [](int level) {
    const double c = level / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  for (int row = 0; row < 2; ++row) {
    for (int col = 0; col < 2; ++col) {
      const cv::Point at(283 + 75 * col, 203 + 75 * row);
      REQUIRE(out.ids.at<std::uint16_t>(at) == 1);
      const cv::Vec3b got = out.color.at<cv::Vec3b>(at);
      for (int c = 0; c < 3; ++c) {
        INFO("region " << row << "," << col << " BGR channel " << c << ": got " << int(got[c]));
        const double expected = srgb8(quad.base_color[2 - c] * linear(regions.at<cv::Vec3b>(row, col)[c]));
        CHECK(std::abs(got[c] - expected) <= 2.0);
      }
    }
  }
}
