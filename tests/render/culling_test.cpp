/// Back-face culling of closed meshes: which meshes qualify
/// (render/mesh_topology.hpp) and that culling leaves every buffer exactly
/// as two-sided drawing gives it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <string>

#include <opencv2/core.hpp>

#include "render/mesh_topology.hpp"
#include "render/renderer.hpp"
#include "tests/scenes/test_scenes.hpp"

#ifdef LCTRACK_HAVE_SCENARIOS
#include "core/kinematics.hpp"
#include "scenarios/ground_truth.hpp"
#include "tests/scenes/seed_scenes.hpp"
#endif

using namespace lct;
using namespace lct::render;
using namespace lct::render::test;

namespace {

TriMesh flipped(TriMesh mesh) {
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
  }
  return mesh;
}

/// Appends `b` to `a` with `b` moved by `offset`.
TriMesh merged(TriMesh a, const TriMesh& b, const Eigen::Vector3f& offset) {
  const auto base = static_cast<std::uint32_t>(a.positions.size());
  for (const auto& p : b.positions) a.positions.push_back(p + offset);
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  for (std::uint32_t i : b.indices) a.indices.push_back(base + i);
  return a;
}

/// Every buffer the renderer has, for comparison.
RenderRequest everything(bool cull) {
  RenderRequest request;
  request.color = request.ids = request.depth = request.points = request.normals = true;
  request.cull_back_faces = cull;
  return request;
}

double max_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  REQUIRE(a.size() == b.size());
  REQUIRE(a.type() == b.type());
  return cv::norm(a, b, cv::NORM_INF);
}

/// Renders with and without culling. The ids must be identical. Colour,
/// depth, points and normals may differ only where the two-sided render lets
/// a back face win a depth tie: a face seen edge-on along a silhouette or
/// crease, or a face of one part touching another (the engine block's walls),
/// which vertex snapping (1/256 px) pushes a few micrometres in front of the
/// visible surface. Measured on the seeds: 0-3 such pixels per 8k-34k
/// foreground pixels, at most 47 um (9.4e-5 z) nearer. A face culled wrongly
/// would instead expose what lies behind it: the far side of a part, at
/// least one part thickness (>= 2 mm in every seed mesh) further away.
/// Returns the number of differing pixels.
int require_same_with_and_without_culling(Renderer& renderer, const PinholeCamera& camera,
                                          const std::vector<SE3>& T_world_link,
                                          const std::string& what) {
  const RenderOutput culled = renderer.render(camera, T_world_link, everything(true));
  const RenderOutput two_sided = renderer.render(camera, T_world_link, everything(false));
  INFO(what);
  const int foreground = cv::countNonZero(two_sided.ids);
  REQUIRE(foreground > 500);
  CHECK(max_abs_diff(culled.ids, two_sided.ids) == 0.0);
  // Every seed mesh and every generated part qualifies, so all are culled.
  CHECK(culled.culled_draws == culled.draws);
  CHECK(two_sided.culled_draws == 0);
  int differing = 0;
  double max_gap_m = 0.0, min_gap_m = 0.0;
  for (int y = 0; y < culled.ids.rows; ++y) {
    for (int x = 0; x < culled.ids.cols; ++x) {
      const bool same = culled.color.at<cv::Vec3b>(y, x) == two_sided.color.at<cv::Vec3b>(y, x) &&
                        culled.depth.at<float>(y, x) == two_sided.depth.at<float>(y, x) &&
                        culled.points.at<cv::Vec3f>(y, x) == two_sided.points.at<cv::Vec3f>(y, x) &&
                        culled.normals.at<cv::Vec3f>(y, x) == two_sided.normals.at<cv::Vec3f>(y, x);
      if (same) continue;
      ++differing;
      const double gap = double{culled.depth.at<float>(y, x)} - two_sided.depth.at<float>(y, x);
      max_gap_m = std::max(max_gap_m, gap);
      min_gap_m = std::min(min_gap_m, gap);
    }
  }
  INFO(differing << " of " << foreground << " foreground pixels differ; culled surface "
                 << min_gap_m << " .. " << max_gap_m << " m behind the two-sided one");
  CHECK(differing * 1000 <= foreground);
  CHECK(min_gap_m >= 0.0);     // culling only removes faces: never nearer
  CHECK(max_gap_m < 0.5e-3);   // a depth tie, not a lost face
  return differing;
}

}  // namespace

TEST_CASE("closed outward meshes qualify for culling, open, inverted or torn ones do not",
          "[render]") {
  const TriMesh box = make_box({0.1f, 0.2f, 0.3f});
  CHECK(is_closed_outward(box));
  CHECK(is_closed_outward(make_box({0.1f, 0.2f, 0.3f}, false)));
  CHECK(is_closed_outward(make_cylinder(0.02f, 0.1f, 48)));
  // Parts may overlap, and may touch along an edge (that edge then has four
  // triangles): the seed engine blocks are built that way.
  CHECK(is_closed_outward(merged(box, make_cylinder(0.05f, 0.4f, 32), {0.0f, 0.0f, 0.0f})));
  CHECK(is_closed_outward(merged(box, box, {0.1f, 0.2f, 0.0f})));

  CHECK_FALSE(is_closed_outward(TriMesh{}));
  CHECK_FALSE(is_closed_outward(make_square(0.1f)));   // a single sheet
  CHECK_FALSE(is_closed_outward(flipped(box)));        // inward-facing
  TriMesh torn = box;
  torn.indices.resize(torn.indices.size() - 3);        // one triangle missing
  CHECK_FALSE(is_closed_outward(torn));
  TriMesh twisted = box;
  std::swap(twisted.indices[1], twisted.indices[2]);   // one triangle wound the wrong way
  CHECK_FALSE(is_closed_outward(twisted));
  // An inverted part next to an outward one, touching along an edge: the
  // total volume is positive, but the inverted part is checked on its own.
  CHECK_FALSE(is_closed_outward(merged(box, flipped(make_box({0.1f, 0.2f, 0.1f})), {0.1f, 0.0f, 0.2f})));
  // Zero-area triangles are ignored, and -0 and +0 are one position.
  TriMesh sliver = box;
  const auto n = static_cast<std::uint32_t>(sliver.positions.size());
  sliver.positions.push_back(sliver.positions[0]);
  sliver.positions.push_back(0.5f * (sliver.positions[0] + sliver.positions[1]));
  sliver.indices.insert(sliver.indices.end(), {0, n + 1, n});  // collinear, zero area
  CHECK(is_closed_outward(sliver));
  TriMesh on_plane = make_box({0.2f, 0.2f, 0.2f}, true);
  for (auto& p : on_plane.positions) p.x() += 0.1f;  // the -x face on x = 0 exactly
  int negated = 0;
  for (auto& p : on_plane.positions) {
    if (p.x() == 0.0f && negated++ % 2 == 0) p.x() = -0.0f;  // some of its copies as -0
  }
  REQUIRE(negated > 1);
  CHECK(is_closed_outward(on_plane));
  // Far from the origin the volume is still measured correctly.
  TriMesh far = box;
  for (auto& p : far.positions) p += Eigen::Vector3f(1000.0f, -2000.0f, 500.0f);
  CHECK(is_closed_outward(far));
}

TEST_CASE("culling back faces changes no buffer of random assemblies", "[render]") {
  Renderer renderer(640, 480);
  std::mt19937 rng(31);
  const Assembly first = random_assembly(rng, SE3::Identity(), 32);
  std::vector<LinkModel> links;
  for (const TriMesh& mesh : first.meshes) {
    REQUIRE(is_closed_outward(mesh));
    links.push_back({{mesh}, LinkRole::kTracked, {}});
  }
  renderer.set_links(links);
  for (int trial = 0; trial < 6; ++trial) {
    const Assembly assembly = random_assembly(rng, SE3::Identity(), 32);
    const PinholeCamera camera = make_camera(640, 480, 600.0, 320.2, 239.7, SE3::Identity());
    require_same_with_and_without_culling(renderer, camera, assembly.T_world_link,
                                          "trial " + std::to_string(trial));
  }
}

TEST_CASE("meshes that cannot be culled exactly are drawn two-sided", "[render]") {
  Renderer renderer(320, 240);
  const PinholeCamera camera = make_camera(320, 240, 300.0, 159.5, 119.5, SE3::Identity());
  RenderRequest request;
  request.color = false;

  SECTION("an inverted cube still shows") {
    renderer.set_links({{{flipped(make_box({0.1f, 0.1f, 0.1f}))}, LinkRole::kTracked, {}}});
    const RenderOutput out =
        renderer.render(camera, {pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.5))}, request);
    CHECK(out.ids.at<std::uint16_t>(120, 160) == 1);
    CHECK(out.culled_draws == 0);
    // The near face (z = 0.45 m), not the far one that culling would leave.
    CHECK(out.depth.at<float>(120, 160) == Approx(0.45).epsilon(1e-5));
  }
  SECTION("a closed box around the camera shows its inside") {
    renderer.set_links({{{make_box({1.0f, 1.0f, 1.0f})}, LinkRole::kTracked, {}}});
    const RenderOutput out =
        renderer.render(camera, {pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.1))}, request);
    CHECK(cv::countNonZero(out.ids) == out.ids.rows * out.ids.cols);
    CHECK(out.culled_draws == 0);
    // The far wall, 0.4 m ahead, is what the centre pixel sees.
    CHECK(out.depth.at<float>(120, 160) == Approx(0.6).epsilon(1e-5));
  }
  SECTION("a mirroring pose flips the winding, so the box is drawn two-sided") {
    renderer.set_links({{{make_box({0.1f, 0.1f, 0.1f})}, LinkRole::kTracked, {}}});
    const Mat3 mirror = Vec3(1.0, 1.0, -1.0).asDiagonal();
    const RenderOutput out = renderer.render(camera, {pose(mirror, Vec3(0.0, 0.0, 0.5))}, request);
    CHECK(out.culled_draws == 0);
    CHECK(out.depth.at<float>(120, 160) == Approx(0.45).epsilon(1e-5));
  }
  SECTION("a closed box cut by an explicit near plane shows its inside") {
    renderer.set_links({{{make_box({0.2f, 0.2f, 0.2f})}, LinkRole::kTracked, {}}});
    request.znear = 0.5;  // the box spans z = 0.4 .. 0.6
    request.zfar = 2.0;
    const RenderOutput out =
        renderer.render(camera, {pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.5))}, request);
    CHECK(out.culled_draws == 0);
    // Two-sided: the inside of the back wall at z = 0.6 fills the cut.
    CHECK(out.ids.at<std::uint16_t>(120, 160) == 1);
    CHECK(out.depth.at<float>(120, 160) == Approx(0.6).epsilon(1e-5));
    // With the near plane in front of the whole box it is culled, and the
    // front wall is what shows.
    request.znear = 0.3;
    const RenderOutput whole =
        renderer.render(camera, {pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.5))}, request);
    CHECK(whole.culled_draws == 1);
    CHECK(whole.depth.at<float>(120, 160) == Approx(0.4).epsilon(1e-5));
  }
}

TEST_CASE("culling applies to static meshes and to regions of interest", "[render]") {
  Renderer renderer(320, 240);
  const PinholeCamera camera = make_camera(320, 240, 300.0, 159.5, 119.5, SE3::Identity());
  renderer.set_links({{{make_cylinder(0.03f, 0.1f, 32)}, LinkRole::kTracked, {}}});
  renderer.add_static_mesh(make_box({0.3f, 0.3f, 0.05f}), pose(Mat3::Identity(), Vec3(0, 0, 0.7)), 9);
  std::mt19937 rng(3);
  const std::vector<SE3> T{pose(random_rotation(rng), Vec3(0.0, 0.0, 0.5))};
  const RenderOutput full = renderer.render(camera, T, everything(true));
  CHECK(full.draws == 2);
  CHECK(full.culled_draws == 2);
  CHECK(full.ids.at<std::uint16_t>(60, 160) == 9);  // the static box, above the cylinder
  RenderRequest request = everything(true);
  request.roi = cv::Rect(101, 57, 97, 131);
  const RenderOutput part = renderer.render(camera, T, request);
  CHECK(part.culled_draws == 2);
  // The tolerances of renderer_test's region-of-interest case: the shifted
  // viewport changes float rounding, not coverage.
  CHECK(max_abs_diff(part.ids, full.ids(request.roi)) == 0.0);
  CHECK(max_abs_diff(part.color, full.color(request.roi)) <= 1.0);
  const cv::Mat depth_error = cv::abs(part.depth - full.depth(request.roi));
  CHECK(cv::countNonZero(depth_error > 1e-5 * full.depth(request.roi)) == 0);
  CHECK(max_abs_diff(part.points, full.points(request.roi)) < 1e-5);
}

TEST_CASE("render writes into the caller's buffers, views included", "[render]") {
  Renderer renderer(320, 240);
  const PinholeCamera camera = make_camera(320, 240, 300.0, 159.5, 119.5, SE3::Identity());
  renderer.set_links({{{make_box({0.1f, 0.1f, 0.1f})}, LinkRole::kTracked, {}}});
  const std::vector<SE3> T{pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.5))};
  RenderOutput out;
  renderer.render(camera, T, everything(true), out);
  const uchar* color = out.color.data;
  const uchar* ids = out.ids.data;
  const uchar* depth = out.depth.data;
  const uchar* points = out.points.data;
  renderer.render(camera, T, everything(true), out);
  CHECK(out.color.data == color);
  CHECK(out.ids.data == ids);
  CHECK(out.depth.data == depth);
  CHECK(out.points.data == points);
  // Colour and points go through OpenCV conversions, which fill views of a
  // larger image in place.
  cv::Mat3b canvas(300, 400, cv::Vec3b(7, 7, 7));
  cv::Mat3f point_canvas(300, 400, cv::Vec3f(-1.0f, -1.0f, -1.0f));
  RenderOutput into;
  into.color = canvas(cv::Rect(40, 30, 320, 240));
  into.points = point_canvas(cv::Rect(40, 30, 320, 240));
  renderer.render(camera, T, everything(true), into);
  CHECK(into.color.data == canvas(cv::Rect(40, 30, 320, 240)).data);
  CHECK(into.points.data == point_canvas(cv::Rect(40, 30, 320, 240)).data);
  CHECK(max_abs_diff(canvas(cv::Rect(40, 30, 320, 240)), out.color) == 0.0);
  CHECK(max_abs_diff(point_canvas(cv::Rect(40, 30, 320, 240)), out.points) == 0.0);
  CHECK(canvas(0, 0) == cv::Vec3b(7, 7, 7));  // outside the view: untouched
}

#ifdef LCTRACK_HAVE_SCENARIOS
TEST_CASE("culling back faces changes no buffer of the seed mechanisms", "[render]") {
  int differing_in_all = 0;
  for (const std::string name : {"piston", "crank3", "pantograph", "fourbar"}) {
    const SeedScene seed = load_seed_scene(name);
    const Scenario& scenario = seed.scenario;
    Renderer renderer(seed.max_width, seed.max_height);
    for (std::size_t k = 0; k < seed.links.size(); ++k) {
      // Every seed mesh is built from closed parts, so all of them are culled.
      INFO(name << " link " << k);
      for (const TriMesh& mesh : seed.links[k].meshes) CHECK(is_closed_outward(mesh));
    }
    renderer.set_links(seed.links);
    ChainData data = make_chain_data(scenario.mechanism);
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> pick(0, std::max(1, scenario.motion.frames) - 1);
    for (int trial = 0; trial < 2; ++trial) {
      const int frame = pick(rng);
      forward_kinematics(scenario.mechanism, ground_truth_state(scenario, frame), data);
      for (const CameraSpec& spec : scenario.cameras) {
        differing_in_all += require_same_with_and_without_culling(
            renderer, spec.camera, data.T_world_link,
            name + " frame " + std::to_string(frame) + " camera " + spec.name);
      }
    }
  }
  // Proof that culling took effect at all: the depth ties that two-sided
  // drawing resolves to a back face show up at a few pixels (16 over these
  // frames with Mesa 22.3); with the GL culling state lost, there would be
  // none, and the comparisons above could not tell.
  CHECK(differing_in_all > 0);
}
#endif
