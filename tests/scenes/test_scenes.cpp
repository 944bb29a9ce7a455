#include "tests/scenes/test_scenes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>

#include <unistd.h>

#include <opencv2/calib3d.hpp>

namespace lct::render::test {

TriMesh make_box(const Eigen::Vector3f& size, bool with_normals) {
  TriMesh mesh;
  const Eigen::Vector3f h = 0.5f * size;
  // Each face: normal axis a, sign s; its 4 corners counter-clockwise from outside.
  for (int axis = 0; axis < 3; ++axis) {
    for (float sign : {-1.0f, 1.0f}) {
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = sign;
      const auto base = static_cast<std::uint32_t>(mesh.positions.size());
      const std::array<std::array<float, 2>, 4> corners{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
      for (const auto& c : corners) {
        Eigen::Vector3f p;
        p[axis] = sign * h[axis];
        p[u] = c[0] * h[u];
        p[v] = sign * c[1] * h[v];
        mesh.positions.push_back(p);
        if (with_normals) mesh.normals.push_back(n);
      }
      for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(base + i);
    }
  }
  return mesh;
}

TriMesh make_cylinder(float radius, float length, int segments, bool with_normals) {
  TriMesh mesh;
  const float h = 0.5f * length;
  const float kTwoPi = 6.28318530717958647692f;
  // Side: two rings with radial normals.
  for (int i = 0; i < segments; ++i) {
    const float a = kTwoPi * static_cast<float>(i) / static_cast<float>(segments);
    const Eigen::Vector3f radial(std::cos(a), std::sin(a), 0.0f);
    for (float z : {-h, h}) {
      mesh.positions.push_back(radius * radial + Eigen::Vector3f(0, 0, z));
      if (with_normals) mesh.normals.push_back(radial);
    }
  }
  for (int i = 0; i < segments; ++i) {
    const auto a0 = static_cast<std::uint32_t>(2 * i);
    const auto a1 = static_cast<std::uint32_t>(2 * ((i + 1) % segments));
    for (std::uint32_t k : {a0, a1, a1 + 1, a0, a1 + 1, a0 + 1}) mesh.indices.push_back(k);
  }
  // Caps: a centre vertex and a ring with axial normals.
  for (float sign : {-1.0f, 1.0f}) {
    const auto centre = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.emplace_back(0.0f, 0.0f, sign * h);
    if (with_normals) mesh.normals.emplace_back(0.0f, 0.0f, sign);
    for (int i = 0; i < segments; ++i) {
      const float a = kTwoPi * static_cast<float>(i) / static_cast<float>(segments);
      mesh.positions.emplace_back(radius * std::cos(a), radius * std::sin(a), sign * h);
      if (with_normals) mesh.normals.emplace_back(0.0f, 0.0f, sign);
    }
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t p0 = centre + 1 + static_cast<std::uint32_t>(i);
      const std::uint32_t p1 = centre + 1 + static_cast<std::uint32_t>((i + 1) % segments);
      if (sign > 0) {
        for (std::uint32_t k : {centre, p0, p1}) mesh.indices.push_back(k);
      } else {
        for (std::uint32_t k : {centre, p1, p0}) mesh.indices.push_back(k);
      }
    }
  }
  return mesh;
}

TriMesh make_square(float size) {
  TriMesh mesh;
  const float s = 0.5f * size;
  mesh.positions = {{-s, -s, 0.0f}, {s, -s, 0.0f}, {s, s, 0.0f}, {-s, s, 0.0f}};
  mesh.normals.assign(4, Eigen::Vector3f(0.0f, 0.0f, 1.0f));
  mesh.indices = {0, 1, 2, 0, 2, 3};
  return mesh;
}

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}

Assembly random_assembly(std::mt19937& rng, const SE3& T_world_cam, int segments) {
  Assembly assembly;
  assembly.meshes.push_back(make_box({0.06f, 0.05f, 0.04f}));
  assembly.meshes.push_back(make_cylinder(0.04f, 0.012f, segments));
  assembly.meshes.push_back(make_cylinder(0.008f, 0.03f, segments / 2, false));
  assembly.meshes.push_back(make_box({0.11f, 0.014f, 0.01f}, false));
  assembly.meshes.push_back(make_cylinder(0.024f, 0.035f, segments));
  std::vector<double> radii;
  for (const TriMesh& mesh : assembly.meshes) {
    double r = 0.0;
    for (const auto& p : mesh.positions) r = std::max(r, static_cast<double>(p.norm()));
    radii.push_back(r);
  }
  std::uniform_real_distribution<double> xy(-0.11, 0.11);
  std::uniform_real_distribution<double> z(0.42, 0.7);
  std::vector<Vec3> centres;
  for (std::size_t k = 0; k < assembly.meshes.size(); ++k) {
    Vec3 c;
    bool clear = false;
    while (!clear) {
      c = Vec3(xy(rng), xy(rng), z(rng));
      clear = true;
      for (std::size_t j = 0; j < centres.size(); ++j) {
        if ((c - centres[j]).norm() < radii[k] + radii[j] + 0.002) clear = false;
      }
    }
    centres.push_back(c);
    SE3 T_cam_link = SE3::Identity();
    T_cam_link.linear() = random_rotation(rng);
    T_cam_link.translation() = c;
    assembly.T_world_link.push_back(T_world_cam * T_cam_link);
  }
  return assembly;
}

std::size_t num_triangles(const Assembly& assembly) {
  std::size_t n = 0;
  for (const TriMesh& mesh : assembly.meshes) n += mesh.num_triangles();
  return n;
}

namespace {

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

double edge(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

}  // namespace

RefImage reference_ids(const std::vector<RefItem>& items, const Mat3& K, int width, int height,
                       int subpixel_bits, double edge_margin_px, double depth_tie_rel) {
  RefImage ref;
  ref.ids = cv::Mat::zeros(height, width, CV_16UC1);
  ref.depth = cv::Mat::zeros(height, width, CV_64FC1);
  ref.uncertain = cv::Mat::zeros(height, width, CV_8UC1);
  ref.depth_tie = cv::Mat::zeros(height, width, CV_8UC1);
  cv::Mat zbuf(height, width, CV_64FC1, cv::Scalar(std::numeric_limits<double>::infinity()));
  // Nearest depth of a link other than the winner: second pass.
  cv::Mat zother(height, width, CV_64FC1, cv::Scalar(std::numeric_limits<double>::infinity()));
  cv::Mat zslack = cv::Mat::zeros(height, width, CV_64FC1);  // depth uncertainty of each
  cv::Mat oslack = cv::Mat::zeros(height, width, CV_64FC1);
  const cv::Matx33d K_cv(K(0, 0), K(0, 1), K(0, 2), K(1, 0), K(1, 1), K(1, 2), K(2, 0), K(2, 1),
                         K(2, 2));
  const double grid = std::ldexp(1.0, subpixel_bits);
  // Half a grid step is a tie; closer than this to one, float rounding in GL
  // may go either way (in grid units: 0.02 = 8e-5 px for 8 bits).
  constexpr double kTieTolerance = 0.02;

  for (int pass = 0; pass < 2; ++pass) {
  for (const RefItem& item : items) {
    const TriMesh& mesh = *item.mesh;
    std::vector<cv::Point3d> p_mesh;
    for (const auto& p : mesh.positions) p_mesh.emplace_back(p.x(), p.y(), p.z());
    cv::Matx33d R_cv;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R_cv(r, c) = item.T_cam_mesh.linear()(r, c);
    }
    cv::Vec3d rvec;
    cv::Rodrigues(R_cv, rvec);
    const Vec3 t = item.T_cam_mesh.translation();
    const cv::Vec3d tvec(t.x(), t.y(), t.z());
    std::vector<cv::Point2d> uv;
    cv::projectPoints(p_mesh, rvec, tvec, K_cv, cv::noArray(), uv);
    // Each vertex coordinate: its snapped value and, near a tie, the other one.
    std::vector<std::array<std::array<double, 2>, 2>> snapped(uv.size());
    std::vector<std::array<bool, 2>> tie(uv.size());
    std::vector<double> z_cam(uv.size());
    for (std::size_t i = 0; i < uv.size(); ++i) {
      const std::array<double, 2> c{uv[i].x, uv[i].y};
      for (int d = 0; d < 2; ++d) {
        const double a = c[d] * grid;
        const double lo = std::floor(a);
        const double frac = a - lo;
        tie[i][d] = std::abs(frac - 0.5) < kTieTolerance;
        const double nearest = frac < 0.5 ? lo : lo + 1.0;
        const double other = frac < 0.5 ? lo + 1.0 : lo;
        snapped[i][d] = {nearest / grid, other / grid};
      }
      const Vec3 p(mesh.positions[i].x(), mesh.positions[i].y(), mesh.positions[i].z());
      z_cam[i] = (item.T_cam_mesh * p).z();
    }
    for (std::size_t f = 0; f + 2 < mesh.indices.size(); f += 3) {
      const std::array<std::uint32_t, 3> v{mesh.indices[f], mesh.indices[f + 1],
                                           mesh.indices[f + 2]};
      // Coordinates at a tie: each combination of their roundings is a variant.
      std::vector<std::pair<int, int>> ties;
      for (int j = 0; j < 3; ++j) {
        for (int d = 0; d < 2; ++d) {
          if (tie[v[j]][d]) ties.emplace_back(j, d);
        }
      }
      const int num_variants = 1 << ties.size();
      std::vector<std::array<Eigen::Vector2d, 3>> variants(num_variants);
      for (int m = 0; m < num_variants; ++m) {
        for (int j = 0; j < 3; ++j) {
          variants[m][j] = {snapped[v[j]][0][0], snapped[v[j]][1][0]};
        }
        for (std::size_t b = 0; b < ties.size(); ++b) {
          if (m & (1 << b)) {
            const auto [j, d] = ties[b];
            variants[m][j][d] = snapped[v[j]][d][1];
          }
        }
      }
      double xmin = 1e30, xmax = -1e30, ymin = 1e30, ymax = -1e30;
      for (const auto& var : variants) {
        for (const auto& q : var) {
          xmin = std::min(xmin, q.x());
          xmax = std::max(xmax, q.x());
          ymin = std::min(ymin, q.y());
          ymax = std::max(ymax, q.y());
        }
      }
      const int x0 = std::max(0, static_cast<int>(std::floor(xmin)) - 1);
      const int x1 = std::min(width - 1, static_cast<int>(std::ceil(xmax)) + 1);
      const int y0 = std::max(0, static_cast<int>(std::floor(ymin)) - 1);
      const int y1 = std::min(height - 1, static_cast<int>(std::ceil(ymax)) + 1);
      for (int py = y0; py <= y1; ++py) {
        for (int px = x0; px <= x1; ++px) {
          const Eigen::Vector2d p(px, py);
          bool near_edge = false;
          int covered_count = 0;
          double z_pixel = 0.0;
          double z_slack = 0.0;
          for (int m = 0; m < num_variants; ++m) {
            const auto& q = variants[m];
            for (int j = 0; j < 3; ++j) {
              if (segment_distance(p, q[j], q[(j + 1) % 3]) <= edge_margin_px) near_edge = true;
            }
            const std::array<double, 3> e{edge(q[1], q[2], p), edge(q[2], q[0], p),
                                          edge(q[0], q[1], p)};
            const bool inside = (e[0] > 0 && e[1] > 0 && e[2] > 0) ||
                                (e[0] < 0 && e[1] < 0 && e[2] < 0);
            if (!inside) continue;
            ++covered_count;
            if (m == 0) {
              // Perspective-correct depth from screen-space barycentrics.
              auto depth_at = [&](const Eigen::Vector2d& r) {
                const std::array<double, 3> b{edge(q[1], q[2], r), edge(q[2], q[0], r),
                                              edge(q[0], q[1], r)};
                const double area = b[0] + b[1] + b[2];
                double inv_z = 0.0;
                for (int j = 0; j < 3; ++j) inv_z += (b[j] / area) / z_cam[v[j]];
                return 1.0 / inv_z;
              };
              z_pixel = depth_at(p);
              // The rasteriser may interpolate over unsnapped vertices: its
              // depth can differ by the screen slope times the snap step.
              const double slope = std::max(std::abs(depth_at(p + Eigen::Vector2d(1, 0)) - z_pixel),
                                            std::abs(depth_at(p + Eigen::Vector2d(0, 1)) - z_pixel));
              z_slack = slope / grid;
            }
          }
          if (near_edge || (covered_count != 0 && covered_count != num_variants)) {
            ref.uncertain.at<std::uint8_t>(py, px) = 255;
          }
          if (covered_count != num_variants || !(z_pixel > 0.0)) continue;
          if (pass == 0 && z_pixel < zbuf.at<double>(py, px)) {
            zbuf.at<double>(py, px) = z_pixel;
            zslack.at<double>(py, px) = z_slack;
            ref.ids.at<std::uint16_t>(py, px) = item.id;
            ref.depth.at<double>(py, px) = z_pixel;
          } else if (pass == 1 && item.id != ref.ids.at<std::uint16_t>(py, px) &&
                     z_pixel < zother.at<double>(py, px)) {
            zother.at<double>(py, px) = z_pixel;
            oslack.at<double>(py, px) = z_slack;
          }
        }
      }
    }
  }
  }
  // Surfaces of two links closer in depth than depth_tie_rel·Z plus their
  // snapping slack: which one a depth buffer keeps is not defined
  // (coincident or intersecting geometry).
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double z1 = ref.depth.at<double>(y, x);
      const double slack = zslack.at<double>(y, x) + oslack.at<double>(y, x);
      if (z1 > 0.0 && zother.at<double>(y, x) - z1 < depth_tie_rel * z1 + slack) {
        ref.depth_tie.at<std::uint8_t>(y, x) = 255;
        ref.uncertain.at<std::uint8_t>(y, x) = 255;
      }
    }
  }
  return ref;
}

SE3 pose(const Mat3& R, const Vec3& t) {
  SE3 T = SE3::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

PinholeCamera make_camera(int width, int height, double f, double cx, double cy,
                          const SE3& T_cam_world) {
  PinholeCamera camera;
  camera.K << f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0;
  camera.width = width;
  camera.height = height;
  camera.T_cam_world = T_cam_world;
  return camera;
}

long resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long size_pages = 0;
  long resident_pages = 0;
  statm >> size_pages >> resident_pages;
  return resident_pages * sysconf(_SC_PAGESIZE);
}

}  // namespace lct::render::test
