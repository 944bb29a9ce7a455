#include "seed_scenes.hpp"

#include <algorithm>
#include <filesystem>

namespace lct::render::test {

SeedScene load_seed_scene(const std::string& name) {
  SeedScene seed;
  seed.scenario = load_scenario(std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios" / name /
                                "scenario.json");
  for (const CameraSpec& c : seed.scenario.cameras) {
    seed.max_width = std::max(seed.max_width, c.camera.width);
    seed.max_height = std::max(seed.max_height, c.camera.height);
  }
  for (int k = 0; k < seed.scenario.mechanism.num_links(); ++k) {
    LinkModel link;
    link.role = seed.scenario.mechanism.links[k].role;
    const auto K = static_cast<std::size_t>(k);
    if (K < seed.scenario.link_meshes.size() && !seed.scenario.link_meshes[K].empty()) {
      link.meshes.push_back(seed.scenario.link_meshes[K]);
    }
    seed.links.push_back(std::move(link));
  }
  return seed;
}

}  // namespace lct::render::test
