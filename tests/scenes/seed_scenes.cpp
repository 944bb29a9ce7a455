#include "tests/scenes/seed_scenes.hpp"

#include <algorithm>
#include <filesystem>

#include "render/link_models.hpp"

namespace lct::render::test {

SeedScene load_seed_scene(const std::string& name) {
  SeedScene seed;
  seed.scenario = load_scenario(std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios" / name /
                                "scenario.json");
  for (const CameraSpec& c : seed.scenario.cameras) {
    seed.max_width = std::max(seed.max_width, c.camera.width);
    seed.max_height = std::max(seed.max_height, c.camera.height);
  }
  seed.links = link_models(seed.scenario.mechanism, seed.scenario.link_meshes);
  return seed;
}

}  // namespace lct::render::test
