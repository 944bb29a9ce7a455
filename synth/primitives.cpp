#include "synth/primitives.hpp"

#include <cmath>
#include <numbers>

namespace lct::synth {

TriMesh make_box(const Eigen::Vector3f& extents, const Eigen::Vector3f& color) {
  TriMesh m;
  m.base_color = color;
  const Eigen::Vector3f h = extents * 0.5f;
  // Six faces with their own vertices so normals stay flat.
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = static_cast<float>(sign);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto base = static_cast<std::uint32_t>(m.positions.size());
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3f p;
        p[axis] = sign * h[axis];
        p[u] = ((k == 1 || k == 2) ? 1.0f : -1.0f) * h[u];
        p[v] = (k >= 2 ? 1.0f : -1.0f) * h[v];
        m.positions.push_back(p);
        m.normals.push_back(n);
      }
      // (u, v) corners: 0 (-,-) 1 (+,-) 2 (+,+) 3 (-,+); u × v = axis direction.
      if (sign > 0) {
        m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      } else {
        m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
      }
    }
  }
  return m;
}

TriMesh make_plane(float width, float height, const Eigen::Vector3f& color, std::vector<Eigen::Vector2f>* uv) {
  TriMesh m;
  m.base_color = color;
  const float w = width * 0.5f, h = height * 0.5f;
  m.positions = {{-w, -h, 0}, {w, -h, 0}, {w, h, 0}, {-w, h, 0}};
  m.normals.assign(4, Eigen::Vector3f::UnitZ());
  m.indices = {0, 1, 2, 0, 2, 3};
  if (uv) *uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return m;
}

TriMesh make_cylinder(float radius, float length, int segments, const Eigen::Vector3f& color) {
  TriMesh m;
  m.base_color = color;
  segments = std::max(segments, 3);
  // Side: two rings with outward normals.
  for (int i = 0; i < segments; ++i) {
    const float a = 2.0f * std::numbers::pi_v<float> * i / segments;
    const Eigen::Vector3f n(std::cos(a), std::sin(a), 0.0f);
    m.positions.push_back(radius * n);
    m.positions.push_back(radius * n + Eigen::Vector3f(0, 0, length));
    m.normals.push_back(n);
    m.normals.push_back(n);
  }
  for (int i = 0; i < segments; ++i) {
    const auto a0 = static_cast<std::uint32_t>(2 * i), a1 = a0 + 1;
    const auto b0 = static_cast<std::uint32_t>(2 * ((i + 1) % segments)), b1 = b0 + 1;
    m.indices.insert(m.indices.end(), {a0, b0, b1, a0, b1, a1});
  }
  // Caps with their own vertices (flat normals).
  for (int cap = 0; cap < 2; ++cap) {
    const float z = cap ? length : 0.0f;
    const Eigen::Vector3f n(0, 0, cap ? 1.0f : -1.0f);
    const auto centre = static_cast<std::uint32_t>(m.positions.size());
    m.positions.emplace_back(0, 0, z);
    m.normals.push_back(n);
    for (int i = 0; i < segments; ++i) {
      const float a = 2.0f * std::numbers::pi_v<float> * i / segments;
      m.positions.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
      m.normals.push_back(n);
    }
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t p = centre + 1 + static_cast<std::uint32_t>(i);
      const std::uint32_t q = centre + 1 + static_cast<std::uint32_t>((i + 1) % segments);
      if (cap) {
        m.indices.insert(m.indices.end(), {centre, p, q});
      } else {
        m.indices.insert(m.indices.end(), {centre, q, p});
      }
    }
  }
  return m;
}

void append_mesh(TriMesh& mesh, const TriMesh& part, const Eigen::Matrix3f& R, const Eigen::Vector3f& t) {
  const auto offset = static_cast<std::uint32_t>(mesh.positions.size());
  for (const auto& p : part.positions) mesh.positions.push_back(R * p + t);
  for (const auto& n : part.normals) mesh.normals.push_back(R * n);
  for (std::uint32_t i : part.indices) mesh.indices.push_back(i + offset);
}

}  // namespace lct::synth
