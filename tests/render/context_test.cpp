#include <catch2/catch.hpp>

#include <GL/glcorearb.h>

#include <random>

#include "core/error.hpp"
#include "render/osmesa_context.hpp"
#include "render/renderer.hpp"
#include "tests/scenes/test_scenes.hpp"

using namespace lct;
using namespace lct::render;
using namespace lct::render::test;

TEST_CASE("OSMesa gives a core profile context of at least 3.3 with 8 subpixel bits",
          "[render]") {
  auto context = create_osmesa_context(640, 480);
  REQUIRE(context->is_current());
  INFO(context->description());
  CHECK_THAT(context->description(), Catch::Contains("Core Profile"));
  const auto get_integer =
      reinterpret_cast<PFNGLGETINTEGERVPROC>(context->get_proc_address("glGetIntegerv"));
  REQUIRE(get_integer != nullptr);
  GLint major = 0, minor = 0, profile = 0, subpixel_bits = 0;
  get_integer(GL_MAJOR_VERSION, &major);
  get_integer(GL_MINOR_VERSION, &minor);
  get_integer(GL_CONTEXT_PROFILE_MASK, &profile);
  get_integer(GL_SUBPIXEL_BITS, &subpixel_bits);
  CHECK(major * 10 + minor >= 33);
  CHECK((profile & GL_CONTEXT_CORE_PROFILE_BIT) != 0);
  // The CPU reference of renderer_test.cpp snaps vertices to this grid.
  CHECK(subpixel_bits == 8);
  CHECK(context->max_width() == 640);
  CHECK(context->max_height() == 480);
}

TEST_CASE("a failed context creation gives a clear error", "[render]") {
  CHECK_THROWS_AS(create_osmesa_context(0, 480), InputError);
  CHECK_THROWS_WITH(create_osmesa_context(0, 480),
                    Catch::Contains("0x480") && Catch::Contains("[1, 4096]"));
  CHECK_THROWS_WITH(create_osmesa_context(640, 4097), Catch::Contains("640x4097"));
  CHECK_THROWS_AS(Renderer(-1, 10), InputError);
  CHECK_THROWS_AS(Renderer(nullptr), InputError);
  // The largest size works and renders.
  Renderer renderer(4096, 4096);
  renderer.set_links({{{make_box({0.1f, 0.1f, 0.1f})}, LinkRole::kTracked, {}}});
  const PinholeCamera camera = make_camera(4096, 4096, 3000.0, 2048.0, 2048.0, SE3::Identity());
  SE3 T = SE3::Identity();
  T.translation() = Vec3(0.0, 0.0, 1.0);
  RenderRequest request;
  request.color = false;
  request.depth = false;
  const RenderOutput out = renderer.render(camera, {T}, request);
  CHECK(out.ids.at<std::uint16_t>(2048, 2048) == 1);
  CHECK(out.ids.at<std::uint16_t>(0, 0) == 0);
}

TEST_CASE("two renderers on one thread keep their own state", "[render]") {
  Renderer a(320, 240);
  Renderer b(320, 240);
  a.set_links({{{make_box({0.1f, 0.1f, 0.1f})}, LinkRole::kTracked, {}}});
  b.set_links({{{make_box({0.3f, 0.3f, 0.3f})}, LinkRole::kTracked, {}}});
  const PinholeCamera camera = make_camera(320, 240, 300.0, 160.0, 120.0, SE3::Identity());
  SE3 T = SE3::Identity();
  T.translation() = Vec3(0.0, 0.0, 1.0);
  const int area_a = cv::countNonZero(a.render(camera, {T}).ids);
  const int area_b = cv::countNonZero(b.render(camera, {T}).ids);
  CHECK(area_a == cv::countNonZero(a.render(camera, {T}).ids));
  CHECK(area_b > 4 * area_a);
}

TEST_CASE("200 renders in a row keep memory flat", "[render][memory]") {
  Renderer renderer(640, 480);
  std::mt19937 rng(3);
  const Assembly assembly = random_assembly(rng, SE3::Identity(), 32);
  std::vector<LinkModel> links;
  for (const TriMesh& mesh : assembly.meshes) links.push_back({{mesh}, LinkRole::kTracked, {}});
  renderer.set_links(links);
  const PinholeCamera camera = make_camera(640, 480, 600.0, 320.0, 240.0, SE3::Identity());
  RenderRequest request;
  request.points = true;
  request.normals = true;
  auto render_some = [&](int n) {
    std::uint64_t checksum = 0;
    for (int i = 0; i < n; ++i) {
      RenderRequest r = request;
      if (i % 3 == 1) r.roi = cv::Rect(i % 200, 20, 300, 200);  // sizes vary, FBO is reused
      const RenderOutput out = renderer.render(camera, assembly.T_world_link, r);
      checksum += static_cast<std::uint64_t>(cv::countNonZero(out.ids));
    }
    return checksum;
  };
  REQUIRE(render_some(20) > 0);  // warm-up: FBO, shader and driver caches
  const long before = resident_bytes();
  REQUIRE(render_some(200) > 0);
  const long after = resident_bytes();
  INFO("resident before " << before << " B, after " << after << " B");
  // One full set of output buffers is 640·480·(3 + 2 + 4 + 12 + 12) B = 10 MB;
  // growth must stay well below a fraction of that.
  CHECK(after - before < 2 * 1024 * 1024);
}
