#pragma once
/// The seed scenarios (scenarios/NAME/scenario.json) ready to render, for the
/// render tests and bench_render. Needs lctrack_scenarios.
#include <string>
#include <vector>

#include "render/renderer.hpp"
#include "scenarios/scenario.hpp"

namespace lct::render::test {

struct SeedScene {
  Scenario scenario;
  std::vector<LinkModel> links;  ///< one per link: its role and committed mesh (none when it has none)
  int max_width = 1;             ///< largest camera, pixels: the renderer's context size
  int max_height = 1;
};

/// Loads scenarios/NAME/scenario.json from the source tree.
SeedScene load_seed_scene(const std::string& name);

}  // namespace lct::render::test
