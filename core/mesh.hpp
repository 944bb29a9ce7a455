#pragma once
/// A triangle mesh in a link's frame, as loaded from glTF (node transforms
/// already applied) or generated. Plain data in core/ so that every module
/// shares it: scenarios/ reads and writes it, render/ draws it.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace lct {

struct TriMesh {
  std::vector<Eigen::Vector3f> positions;  ///< metres, link frame
  std::vector<Eigen::Vector3f> normals;    ///< unit, same size as positions (may be empty: flat shading)
  std::vector<std::uint32_t> indices;      ///< 3 per triangle, counter-clockwise seen from outside
  /// Texture coordinates, one per position or none (glTF convention: (0, 0)
  /// is the texture image's top-left, (1, 1) its bottom-right). The image
  /// itself is not core's: scenarios/ loads it beside the mesh, render/ draws it.
  std::vector<Eigen::Vector2f> texcoords;
  /// Linear RGB in [0, 1]; with a texture, the factor the texture's (linear)
  /// colour is multiplied by.
  Eigen::Vector3f base_color{0.8f, 0.8f, 0.8f};

  std::size_t num_triangles() const { return indices.size() / 3; }
  bool empty() const { return indices.empty(); }
};

}  // namespace lct
