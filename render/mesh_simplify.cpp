#include "render/mesh_simplify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace lct::render {

TriMesh cluster_vertices(const TriMesh& mesh, float cell_m) {
  if (!(cell_m > 0.0f) || !std::isfinite(cell_m) || mesh.positions.empty() || mesh.indices.empty()) return mesh;
  for (const std::uint32_t i : mesh.indices)
    if (i >= mesh.positions.size()) return mesh;  // malformed: left for the renderer to refuse
  Eigen::Vector3f lo = mesh.positions.front(), hi = lo;
  for (const Eigen::Vector3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  constexpr int kBits = 21;
  constexpr float kCellsPerAxis = static_cast<float>((1 << kBits) - 1);
  const float extent = (hi - lo).maxCoeff();
  const float cell = std::max(cell_m, extent / kCellsPerAxis);
  TriMesh out;
  out.base_color = mesh.base_color;
  std::unordered_map<std::uint64_t, std::uint32_t> cluster_of_cell;
  cluster_of_cell.reserve(mesh.positions.size());
  std::vector<std::uint32_t> cluster(mesh.positions.size());
  std::vector<float> count;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3f q = (mesh.positions[i] - lo) / cell;
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const auto c = static_cast<std::uint64_t>(std::min(kCellsPerAxis, std::max(0.0f, std::floor(q[a]))));
      key = (key << kBits) | c;
    }
    const auto [it, added] = cluster_of_cell.try_emplace(key, static_cast<std::uint32_t>(out.positions.size()));
    if (added) {
      out.positions.push_back(Eigen::Vector3f::Zero());
      count.push_back(0.0f);
    }
    cluster[i] = it->second;
    out.positions[it->second] += mesh.positions[i];
    count[it->second] += 1.0f;
  }
  for (std::size_t k = 0; k < out.positions.size(); ++k) out.positions[k] /= count[k];
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t a = cluster[mesh.indices[t]], b = cluster[mesh.indices[t + 1]], c = cluster[mesh.indices[t + 2]];
    if (a == b || b == c || a == c) continue;
    out.indices.insert(out.indices.end(), {a, b, c});
  }
  return out;
}

}  // namespace lct::render
