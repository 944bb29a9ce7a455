#include "scenarios/mesh_primitives.hpp"

#include <algorithm>
#include <cmath>

namespace lct::meshgen {
namespace {

std::uint32_t vertex(TriMesh& mesh, const Vec3& p, const Vec3& n) {
  mesh.positions.emplace_back(p.cast<float>());
  mesh.normals.emplace_back(n.normalized().cast<float>());
  return static_cast<std::uint32_t>(mesh.positions.size() - 1);
}

/// Triangle with its own flat normal, oriented so the normal points along `outward`.
void flat_tri(TriMesh& mesh, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  if (n.norm() < 1e-18) return;
  const std::uint32_t i = vertex(mesh, a, n), j = vertex(mesh, b, n), k = vertex(mesh, c, n);
  mesh.indices.insert(mesh.indices.end(), {i, j, k});
}

void flat_quad(TriMesh& mesh, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  flat_tri(mesh, a, b, c);
  flat_tri(mesh, a, c, d);
}

/// Two unit vectors completing `axis` to a right-handed frame.
void basis(const Vec3& axis, Vec3& e1, Vec3& e2) {
  const Vec3 z = axis.normalized();
  const Vec3 t = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  e1 = (t - t.dot(z) * z).normalized();
  e2 = z.cross(e1);
}

/// Convex hull (counter-clockwise) of 2D points, Andrew's monotone chain.
std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/// Extrudes a convex CCW outline (in the u, v plane) by ± thickness/2 along u × v.
void extrude(TriMesh& mesh, const Vec3& origin, const Vec3& u, const Vec3& v,
             const std::vector<Eigen::Vector2d>& outline, double thickness) {
  const Vec3 w = u.cross(v).normalized();
  const std::size_t n = outline.size();
  std::vector<Vec3> top(n), bottom(n);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : outline) c += p / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = origin + outline[i].x() * u + outline[i].y() * v;
    top[i] = p + 0.5 * thickness * w;
    bottom[i] = p - 0.5 * thickness * w;
  }
  const Vec3 ct = origin + c.x() * u + c.y() * v + 0.5 * thickness * w;
  const Vec3 cb = ct - thickness * w;
  // Caps: one shared normal each, fans from the centroid.
  const std::uint32_t it = vertex(mesh, ct, w), ib = vertex(mesh, cb, -w);
  std::vector<std::uint32_t> vt(n), vb(n);
  for (std::size_t i = 0; i < n; ++i) {
    vt[i] = vertex(mesh, top[i], w);
    vb[i] = vertex(mesh, bottom[i], -w);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    mesh.indices.insert(mesh.indices.end(), {it, vt[i], vt[j]});
    mesh.indices.insert(mesh.indices.end(), {ib, vb[j], vb[i]});
  }
  // Sides: smooth normals along the outline (outward in the plane).
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const Eigen::Vector2d e = outline[j] - outline[i];
    const Vec3 out = (e.y() * u - e.x() * v).normalized();
    const std::uint32_t a = vertex(mesh, bottom[i], out), b = vertex(mesh, bottom[j], out), cc = vertex(mesh, top[j], out),
                        d = vertex(mesh, top[i], out);
    mesh.indices.insert(mesh.indices.end(), {a, b, cc, a, cc, d});
  }
}

}  // namespace

void add_cylinder(TriMesh& mesh, const Vec3& a, const Vec3& b, double radius, int segments) {
  Vec3 e1, e2;
  basis(b - a, e1, e2);
  const Vec3 z = (b - a).normalized();
  const std::uint32_t ca = vertex(mesh, a, -z), cb = vertex(mesh, b, z);
  std::vector<std::uint32_t> ra, rb, sa, sb;
  for (int i = 0; i < segments; ++i) {
    const double t = 2.0 * M_PI * i / segments;
    const Vec3 r = std::cos(t) * e1 + std::sin(t) * e2;
    ra.push_back(vertex(mesh, a + radius * r, -z));
    rb.push_back(vertex(mesh, b + radius * r, z));
    sa.push_back(vertex(mesh, a + radius * r, r));
    sb.push_back(vertex(mesh, b + radius * r, r));
  }
  for (int i = 0; i < segments; ++i) {
    const auto k = static_cast<std::size_t>(i), l = static_cast<std::size_t>((i + 1) % segments);
    mesh.indices.insert(mesh.indices.end(), {ca, ra[l], ra[k]});
    mesh.indices.insert(mesh.indices.end(), {cb, rb[k], rb[l]});
    mesh.indices.insert(mesh.indices.end(), {sa[k], sa[l], sb[l], sa[k], sb[l], sb[k]});
  }
}

void add_sphere(TriMesh& mesh, const Vec3& center, double radius, int segments) {
  const int bands = std::max(2, segments / 2);
  const auto first = static_cast<std::uint32_t>(mesh.positions.size());
  // Rows of segments + 1 vertices (the seam duplicated), pole to pole.
  for (int b = 0; b <= bands; ++b) {
    const double polar = M_PI * b / bands;
    for (int i = 0; i <= segments; ++i) {
      const double t = 2.0 * M_PI * i / segments;
      const Vec3 n(std::sin(polar) * std::cos(t), std::sin(polar) * std::sin(t), std::cos(polar));
      vertex(mesh, center + radius * n, n);
    }
  }
  const auto row = static_cast<std::uint32_t>(segments + 1);
  for (int b = 0; b < bands; ++b) {
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t a = first + static_cast<std::uint32_t>(b) * row + static_cast<std::uint32_t>(i);
      const std::uint32_t c = a + row;
      // Outward (counter-clockwise seen from outside); the pole rows' degenerate halves are skipped.
      if (b > 0) mesh.indices.insert(mesh.indices.end(), {a, c, a + 1});
      if (b < bands - 1) mesh.indices.insert(mesh.indices.end(), {a + 1, c, c + 1});
    }
  }
}

void add_tube(TriMesh& mesh, const Vec3& a, const Vec3& b, double inner_radius, double outer_radius, int segments,
              double arc0, double arc1, const Vec3& reference) {
  const Vec3 z = (b - a).normalized();
  const Vec3 e1 = (reference - reference.dot(z) * z).normalized();
  const Vec3 e2 = z.cross(e1);
  const bool closed = std::abs(arc1 - arc0 - 2.0 * M_PI) < 1e-9;
  const int n = std::max(1, static_cast<int>(std::ceil(segments * (arc1 - arc0) / (2.0 * M_PI))));
  std::vector<Vec3> dir(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) {
    const double t = arc0 + (arc1 - arc0) * i / n;
    dir[static_cast<std::size_t>(i)] = std::cos(t) * e1 + std::sin(t) * e2;
  }
  for (int i = 0; i < n; ++i) {
    const Vec3& d0 = dir[static_cast<std::size_t>(i)];
    const Vec3& d1 = dir[static_cast<std::size_t>(i) + 1];
    // Outer surface (smooth), inner surface (smooth, facing the axis).
    std::uint32_t o[4] = {vertex(mesh, a + outer_radius * d0, d0), vertex(mesh, a + outer_radius * d1, d1),
                          vertex(mesh, b + outer_radius * d1, d1), vertex(mesh, b + outer_radius * d0, d0)};
    mesh.indices.insert(mesh.indices.end(), {o[0], o[1], o[2], o[0], o[2], o[3]});
    std::uint32_t in[4] = {vertex(mesh, a + inner_radius * d0, -d0), vertex(mesh, a + inner_radius * d1, -d1),
                           vertex(mesh, b + inner_radius * d1, -d1), vertex(mesh, b + inner_radius * d0, -d0)};
    mesh.indices.insert(mesh.indices.end(), {in[0], in[2], in[1], in[0], in[3], in[2]});
    // End rings.
    flat_quad(mesh, a + inner_radius * d0, a + inner_radius * d1, a + outer_radius * d1, a + outer_radius * d0);
    flat_quad(mesh, b + inner_radius * d0, b + outer_radius * d0, b + outer_radius * d1, b + inner_radius * d1);
  }
  if (!closed) {
    const Vec3& d0 = dir.front();
    const Vec3& d1 = dir.back();
    flat_quad(mesh, a + inner_radius * d0, a + outer_radius * d0, b + outer_radius * d0, b + inner_radius * d0);
    flat_quad(mesh, a + inner_radius * d1, b + inner_radius * d1, b + outer_radius * d1, a + outer_radius * d1);
  }
}

void add_box(TriMesh& mesh, const Vec3& center, const Vec3& size, const Mat3& R) {
  const Vec3 h = 0.5 * size;
  auto p = [&](double x, double y, double z) { return Vec3(center + R * Vec3(x * h.x(), y * h.y(), z * h.z())); };
  flat_quad(mesh, p(1, -1, -1), p(1, 1, -1), p(1, 1, 1), p(1, -1, 1));      // +x
  flat_quad(mesh, p(-1, -1, -1), p(-1, -1, 1), p(-1, 1, 1), p(-1, 1, -1));  // -x
  flat_quad(mesh, p(-1, 1, -1), p(-1, 1, 1), p(1, 1, 1), p(1, 1, -1));      // +y
  flat_quad(mesh, p(-1, -1, -1), p(1, -1, -1), p(1, -1, 1), p(-1, -1, 1));  // -y
  flat_quad(mesh, p(-1, -1, 1), p(1, -1, 1), p(1, 1, 1), p(-1, 1, 1));      // +z
  flat_quad(mesh, p(-1, -1, -1), p(-1, 1, -1), p(1, 1, -1), p(1, -1, -1));  // -z
}

void add_hull_plate(TriMesh& mesh, const Vec3& origin, const Vec3& u, const Vec3& v,
                    const std::vector<Eigen::Vector3d>& circles_uvr, double thickness, int segments) {
  std::vector<Eigen::Vector2d> pts;
  for (const auto& c : circles_uvr)
    for (int i = 0; i < segments; ++i) {
      const double t = 2.0 * M_PI * i / segments;
      pts.emplace_back(c.x() + c.z() * std::cos(t), c.y() + c.z() * std::sin(t));
    }
  extrude(mesh, origin, u, v, hull(pts), thickness);
}

void add_web(TriMesh& mesh, const Vec3& a, double ra, const Vec3& b, double rb, double thickness, const Vec3& normal,
             int segments) {
  const Vec3 w = normal.normalized();
  const Vec3 u = ((b - a) - (b - a).dot(w) * w).normalized();
  const Vec3 v = w.cross(u);
  const double len = (b - a).dot(u);
  add_hull_plate(mesh, a, u, v, {Eigen::Vector3d(0, 0, ra), Eigen::Vector3d(len, 0, rb)}, thickness, segments);
}

void add_bar(TriMesh& mesh, const Vec3& a, const Vec3& b, double width, double thickness, const Vec3& normal,
             int segments) {
  add_web(mesh, a, 0.5 * width, b, 0.5 * width, thickness, normal, segments);
}

}  // namespace lct::meshgen
