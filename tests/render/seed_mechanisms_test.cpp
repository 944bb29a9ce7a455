#include <catch2/catch.hpp>

#include <random>
#include <string>

#include "core/kinematics.hpp"
#include "render/renderer.hpp"
#include "scenarios/ground_truth.hpp"
#include "scenarios/scenario.hpp"
#include "tests/scenes/seed_scenes.hpp"
#include "tests/scenes/test_scenes.hpp"

using namespace lct;
using namespace lct::render;
using namespace lct::render::test;

namespace {

constexpr int kSubpixelBits = 8;  // llvmpipe, checked in context_test.cpp

/// Renders random ground-truth frames of a seed scenario with its own cameras
/// and compares every link's id with the cv::projectPoints reference.
void check_seed_scenario(const std::string& name) {
  const SeedScene seed = load_seed_scene(name);
  const Scenario& scenario = seed.scenario;
  const std::vector<LinkModel>& links = seed.links;
  REQUIRE(!scenario.cameras.empty());
  Renderer renderer(seed.max_width, seed.max_height);
  renderer.set_links(links);
  ChainData data = make_chain_data(scenario.mechanism);
  std::mt19937 rng(17);
  const int frames = std::max(1, scenario.motion.frames);
  std::uniform_int_distribution<int> pick(0, frames - 1);
  for (int trial = 0; trial < 3; ++trial) {
    const int frame = pick(rng);
    forward_kinematics(scenario.mechanism, ground_truth_state(scenario, frame), data);
    for (const CameraSpec& spec : scenario.cameras) {
      RenderRequest request;
      request.color = false;
      request.depth = false;
      const RenderOutput out = renderer.render(spec.camera, data.T_world_link, request);
      std::vector<RefItem> items;
      for (int k = 0; k < scenario.mechanism.num_links(); ++k) {
        if (links[k].role == LinkRole::kHidden || links[k].meshes.empty()) continue;
        items.push_back({&links[k].meshes[0], spec.camera.T_cam_world * data.T_world_link[k],
                         static_cast<std::uint16_t>(k + 1)});
      }
      const RefImage ref = reference_ids(items, spec.camera.K, spec.camera.width,
                                         spec.camera.height, kSubpixelBits);
      int mismatches = 0, foreground = 0;
      for (int y = 0; y < out.ids.rows; ++y) {
        for (int x = 0; x < out.ids.cols; ++x) {
          if (ref.uncertain.at<std::uint8_t>(y, x)) continue;
          const std::uint16_t expected = ref.ids.at<std::uint16_t>(y, x);
          if (expected != 0) ++foreground;
          if (out.ids.at<std::uint16_t>(y, x) != expected) ++mismatches;
        }
      }
      // Pixels left out where two links' surfaces coincide in depth (pins in
      // eyes, stacked bars): reported, and bounded so they cannot hide much.
      const int ties = cv::countNonZero(ref.depth_tie);
      INFO(name << " frame " << frame << " camera " << spec.name << ": " << mismatches
                << " mismatches, " << foreground << " foreground pixels compared, " << ties
                << " left out as depth ties");
      CHECK(ties < foreground / 10);
      CHECK(mismatches == 0);
      CHECK(foreground > 1000);
    }
  }
}

}  // namespace

TEST_CASE("piston link ids equal the cv::projectPoints reference", "[render]") {
  check_seed_scenario("piston");
}

TEST_CASE("crank3 link ids equal the cv::projectPoints reference", "[render]") {
  check_seed_scenario("crank3");
}

TEST_CASE("pantograph link ids equal the cv::projectPoints reference", "[render]") {
  check_seed_scenario("pantograph");
}
