#include "render/link_models.hpp"

#include <string>

#include "core/error.hpp"

namespace lct::render {

std::vector<LinkModel> link_models(const Mechanism& mechanism, const std::vector<TriMesh>& link_meshes,
                                   const std::vector<cv::Mat>& link_textures) {
  if (static_cast<int>(link_meshes.size()) != mechanism.num_links()) {
    throw std::logic_error("render: expected one mesh per link of mechanism '" + mechanism.name + "' (" +
                     std::to_string(mechanism.num_links()) + "), got " + std::to_string(link_meshes.size()));
  }
  std::vector<LinkModel> models(link_meshes.size());
  for (std::size_t k = 0; k < models.size(); ++k) {
    models[k].role = mechanism.links[k].role;
    if (models[k].role == LinkRole::kHidden || link_meshes[k].empty()) continue;
    models[k].meshes.push_back(link_meshes[k]);
    if (k < link_textures.size() && !link_textures[k].empty()) models[k].textures.push_back(link_textures[k]);
  }
  return models;
}

}  // namespace lct::render
