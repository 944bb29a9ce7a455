#include "render/mesh_topology.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <vector>

#include <Eigen/Geometry>

namespace lct::render {
namespace {

/// Bit pattern of a position, -0 folded onto +0.
std::array<std::uint32_t, 3> bits_of(const Eigen::Vector3f& p) {
  std::array<std::uint32_t, 3> k{};
  for (int i = 0; i < 3; ++i) {
    const float v = p[i] == 0.0f ? 0.0f : p[i];
    std::memcpy(&k[static_cast<std::size_t>(i)], &v, sizeof(float));
  }
  return k;
}

/// Union-find over triangles.
struct Parts {
  std::vector<std::uint32_t> parent;
  explicit Parts(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

/// One triangle's use of an edge: the edge as (smaller, larger) welded
/// index, and whether the triangle runs along it from smaller to larger.
struct HalfEdge {
  std::uint64_t edge;
  std::uint32_t triangle;
  bool forwards;
};

}  // namespace

bool is_closed_outward(const TriMesh& mesh) {
  if (mesh.indices.empty() || mesh.indices.size() % 3 != 0) return false;
  const std::size_t num_triangles = mesh.indices.size() / 3;
  if (mesh.positions.size() > std::numeric_limits<std::uint32_t>::max() ||
      num_triangles > std::numeric_limits<std::uint32_t>::max()) {
    return false;
  }
  for (std::uint32_t i : mesh.indices) {
    if (i >= mesh.positions.size()) return false;
  }

  // Weld bit-identical positions (sorting, no hashing): generated meshes
  // split vertices at creases (own normals per face), which leaves the
  // surface closed.
  std::vector<std::uint32_t> order(mesh.positions.size());
  std::iota(order.begin(), order.end(), 0u);
  std::vector<std::array<std::uint32_t, 3>> bits(mesh.positions.size());
  for (std::size_t i = 0; i < bits.size(); ++i) bits[i] = bits_of(mesh.positions[i]);
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return bits[a] < bits[b]; });
  std::vector<std::uint32_t> welded(mesh.positions.size());
  std::vector<Eigen::Vector3d> points;
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k == 0 || bits[order[k]] != bits[order[k - 1]]) {
      points.push_back(mesh.positions[order[k]].cast<double>());
    }
    welded[order[k]] = static_cast<std::uint32_t>(points.size() - 1);
  }
  auto corners = [&](std::size_t t) {
    return std::array<std::uint32_t, 3>{welded[mesh.indices[3 * t]], welded[mesh.indices[3 * t + 1]],
                                        welded[mesh.indices[3 * t + 2]]};
  };

  // Every edge use of the triangles with three distinct corners and
  // non-zero area, grouped by edge.
  std::vector<HalfEdge> uses;
  uses.reserve(mesh.indices.size());
  std::vector<std::uint32_t> kept;
  kept.reserve(num_triangles);
  for (std::size_t t = 0; t < num_triangles; ++t) {
    const auto v = corners(t);
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) continue;
    if ((points[v[1]] - points[v[0]]).cross(points[v[2]] - points[v[0]]).squaredNorm() == 0.0) {
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = v[static_cast<std::size_t>(i)];
      const std::uint32_t b = v[static_cast<std::size_t>((i + 1) % 3)];
      uses.push_back({(static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b),
                      static_cast<std::uint32_t>(t), a < b});
    }
    kept.push_back(static_cast<std::uint32_t>(t));
  }
  if (kept.empty()) return false;
  std::sort(uses.begin(), uses.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.edge != y.edge ? x.edge < y.edge : x.forwards < y.forwards;
  });

  // Closed and consistently wound: each edge used as often forwards as
  // backwards. Triangles form one part across an edge used exactly once each
  // way; parts that only touch along an edge (boxes meeting at a corner
  // line) stay apart, and such shared edges are checked per part below.
  Parts parts(num_triangles);
  std::vector<std::pair<std::size_t, std::size_t>> shared;  // runs [begin, end) of uses
  for (std::size_t begin = 0; begin < uses.size();) {
    std::size_t end = begin;
    int balance = 0;
    while (end < uses.size() && uses[end].edge == uses[begin].edge) {
      balance += uses[end].forwards ? 1 : -1;
      ++end;
    }
    if (balance != 0) return false;
    if (end - begin == 2) {
      parts.join(uses[begin].triangle, uses[begin + 1].triangle);
    } else {
      shared.emplace_back(begin, end);
    }
    begin = end;
  }

  // Parts numbered densely.
  std::vector<std::uint32_t> part_of(num_triangles, 0);
  std::vector<std::uint32_t> number_of_root(num_triangles, std::numeric_limits<std::uint32_t>::max());
  std::uint32_t num_parts = 0;
  for (std::uint32_t t : kept) {
    std::uint32_t& number = number_of_root[parts.find(t)];
    if (number == std::numeric_limits<std::uint32_t>::max()) number = num_parts++;
    part_of[t] = number;
  }

  // Each part must be closed by itself: along a shared edge, its own uses
  // balance too (else two parts would each be open, glued together).
  std::vector<std::pair<std::uint32_t, int>> per_part;
  for (const auto& [begin, end] : shared) {
    per_part.clear();
    for (std::size_t k = begin; k < end; ++k) {
      per_part.emplace_back(part_of[uses[k].triangle], uses[k].forwards ? 1 : -1);
    }
    std::sort(per_part.begin(), per_part.end());
    for (std::size_t k = 0; k < per_part.size();) {
      int balance = 0;
      const std::uint32_t part = per_part[k].first;
      for (; k < per_part.size() && per_part[k].first == part; ++k) balance += per_part[k].second;
      if (balance != 0) return false;
    }
  }

  // Signed volume of each part (divergence theorem), relative to the part's
  // first vertex so that the sum does not cancel far from the origin.
  std::vector<double> volume(num_parts, 0.0);
  std::vector<Eigen::Vector3d> origin(num_parts);
  std::vector<bool> has_origin(num_parts, false);
  for (std::uint32_t t : kept) {
    const auto v = corners(t);
    const std::uint32_t part = part_of[t];
    if (!has_origin[part]) {
      origin[part] = points[v[0]];
      has_origin[part] = true;
    }
    const Eigen::Vector3d& o = origin[part];
    volume[part] += (points[v[0]] - o).dot((points[v[1]] - o).cross(points[v[2]] - o)) / 6.0;
  }
  return std::all_of(volume.begin(), volume.end(), [](double v) { return v > 0.0; });
}

}  // namespace lct::render
