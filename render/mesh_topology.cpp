#include "render/mesh_topology.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

namespace lct::render {
namespace {

struct PositionKey {
  std::array<std::uint32_t, 3> bits;
  bool operator==(const PositionKey& o) const { return bits == o.bits; }
};

struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the three words
    for (std::uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
    return static_cast<std::size_t>(h);
  }
};

PositionKey key_of(const Eigen::Vector3f& p) {
  PositionKey k{};
  for (int i = 0; i < 3; ++i) {
    const float v = p[i] == 0.0f ? 0.0f : p[i];  // -0 and +0 are one position
    std::memcpy(&k.bits[static_cast<std::size_t>(i)], &v, sizeof(float));
  }
  return k;
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

/// Union-find over triangles.
struct Parts {
  std::vector<std::size_t> parent;
  explicit Parts(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

}  // namespace

bool is_closed_outward(const TriMesh& mesh) {
  if (mesh.indices.empty() || mesh.indices.size() % 3 != 0) return false;
  for (std::uint32_t i : mesh.indices) {
    if (i >= mesh.positions.size()) return false;
  }
  // Weld bit-identical positions: generated meshes split vertices at creases
  // (own normals per face), which leaves the surface closed.
  std::unordered_map<PositionKey, std::uint32_t, PositionHash> welded_of;
  welded_of.reserve(mesh.positions.size());
  std::vector<std::uint32_t> welded(mesh.positions.size());
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto [it, added] =
        welded_of.try_emplace(key_of(mesh.positions[i]), static_cast<std::uint32_t>(points.size()));
    if (added) points.push_back(mesh.positions[i].cast<double>());
    welded[i] = it->second;
  }

  // Directed edges: how often each occurs and the first triangle using it.
  struct EdgeUse {
    int count = 0;
    std::size_t triangle = 0;
  };
  const std::size_t num_triangles = mesh.indices.size() / 3;
  std::unordered_map<std::uint64_t, EdgeUse> uses;
  uses.reserve(mesh.indices.size());
  std::vector<std::size_t> kept;  // triangles with three distinct corners and non-zero area
  kept.reserve(num_triangles);
  auto corners = [&](std::size_t t) {
    return std::array<std::uint32_t, 3>{welded[mesh.indices[3 * t]], welded[mesh.indices[3 * t + 1]],
                                        welded[mesh.indices[3 * t + 2]]};
  };
  for (std::size_t t = 0; t < num_triangles; ++t) {
    const auto [a, b, c] = corners(t);
    if (a == b || b == c || c == a) continue;
    if ((points[b] - points[a]).cross(points[c] - points[a]).squaredNorm() == 0.0) continue;
    for (const std::uint64_t e : {edge_key(a, b), edge_key(b, c), edge_key(c, a)}) {
      EdgeUse& use = uses[e];
      if (use.count++ == 0) use.triangle = t;
    }
    kept.push_back(t);
  }
  if (kept.empty()) return false;

  // Closed and consistently wound: each edge as often forwards as backwards.
  // Triangles form one part across an edge used exactly once each way; parts
  // that only touch along an edge (boxes meeting at a corner line) stay apart.
  Parts parts(num_triangles);
  for (const auto& [e, use] : uses) {
    const auto reverse = uses.find((e << 32) | (e >> 32));
    if (reverse == uses.end() || reverse->second.count != use.count) return false;
    if (use.count == 1) parts.join(use.triangle, reverse->second.triangle);
  }
  // Every part must be closed by itself: its own uses of each edge balance.
  std::unordered_map<std::uint64_t, int> balance;  // (part, undirected edge) -> forwards - backwards
  for (std::size_t t : kept) {
    const auto v = corners(t);
    const std::uint64_t part = parts.find(t);
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = v[static_cast<std::size_t>(i)];
      const std::uint32_t b = v[static_cast<std::size_t>((i + 1) % 3)];
      // Welded indices < 2^21 keep the combined key unique; larger meshes
      // fall back to two-sided drawing.
      if (a >= (1u << 21) || b >= (1u << 21) || part >= (1ull << 22)) return false;
      const std::uint64_t key = (part << 42) | (static_cast<std::uint64_t>(std::min(a, b)) << 21) | std::max(a, b);
      balance[key] += a < b ? 1 : -1;
    }
  }
  for (const auto& [key, sum] : balance) {
    if (sum != 0) return false;
  }

  // Signed volume of each part (divergence theorem), relative to the part's
  // first vertex so that the sum does not cancel far from the origin.
  std::unordered_map<std::size_t, std::pair<Eigen::Vector3d, double>> volume;
  for (std::size_t t : kept) {
    const Eigen::Vector3d& p0 = points[welded[mesh.indices[3 * t]]];
    const Eigen::Vector3d& p1 = points[welded[mesh.indices[3 * t + 1]]];
    const Eigen::Vector3d& p2 = points[welded[mesh.indices[3 * t + 2]]];
    auto [it, added] = volume.try_emplace(parts.find(t), p0, 0.0);
    const Eigen::Vector3d& o = it->second.first;
    it->second.second += (p0 - o).dot((p1 - o).cross(p2 - o)) / 6.0;
  }
  for (const auto& [part, v] : volume) {
    if (!(v.second > 0.0)) return false;
  }
  return true;
}

}  // namespace lct::render
