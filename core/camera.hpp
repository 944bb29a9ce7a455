#pragma once
/// Ideal (undistorted) pinhole camera with OpenCV's conventions: x right,
/// y down, z forward; pixel (0, 0) is the centre of the top-left pixel.
/// Lens distortion is handled at the image level (OpenCV) outside core/.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/plucker.hpp"
#include "core/types.hpp"

namespace lct {

struct PinholeCamera {
  Mat3 K = Mat3::Identity();  ///< intrinsics [fx s cx; 0 fy cy; 0 0 1], pixels
  int width = 0;              ///< pixels
  int height = 0;             ///< pixels
  SE3 T_cam_world = SE3::Identity();

  /// Camera centre in world coordinates, m.
  Vec3 center_world() const { return T_cam_world.inverse().translation(); }

  /// Camera-frame point of a world point.
  Vec3 to_camera(const Vec3& p_world) const { return T_cam_world * p_world; }

  /// Pixel of a world point (the same as cv::projectPoints with zero
  /// distortion). Undefined for points with camera-frame z <= 0.
  Eigen::Vector2d project(const Vec3& p_world) const { return project_camera(to_camera(p_world)); }

  /// Pixel of a camera-frame point. Undefined for z <= 0.
  Eigen::Vector2d project_camera(const Vec3& p_cam) const {
    const Vec3 p = K * p_cam;
    return p.head<2>() / p.z();
  }

  /// Unit viewing direction of a pixel in world coordinates.
  Vec3 direction_world(const Eigen::Vector2d& pixel) const {
    const Vec3 d_cam = K.inverse() * Vec3(pixel.x(), pixel.y(), 1.0);
    return (T_cam_world.linear().transpose() * d_cam).normalized();
  }

  /// The world ray through a pixel as a Plücker line (eq. 3): it passes
  /// through the camera centre with direction n, moment m = c × n.
  PluckerLine ray_world(const Eigen::Vector2d& pixel) const {
    PluckerLine line;
    line.n = direction_world(pixel);
    line.m = center_world().cross(line.n);
    return line;
  }
};

/// Whether n coefficients form an OpenCV distortion vector (k1 k2 p1 p2
/// [k3 [k4 k5 k6 [s1 s2 s3 s4 [τx τy]]]]): 4, 5, 8, 12 or 14.
inline bool is_opencv_distortion_size(std::size_t n) {
  return n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

/// OpenCV's radial distortion of a normalised radius r: r (1 + k1 r² + k2 r⁴
/// + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶), with D's coefficients (the
/// tangential and thin-prism terms left out).
inline double radial_distortion(const std::vector<double>& D, double r) {
  const auto k = [&](std::size_t i) { return i < D.size() ? D[i] : 0.0; };
  const double r2 = r * r;
  return r * (1 + r2 * (k(0) + r2 * (k(1) + r2 * k(4)))) / (1 + r2 * (k(5) + r2 * (k(6) + r2 * k(7))));
}

/// The normalised radius of an image's farthest corner from the principal
/// point: max |K⁻¹ (u, v, 1)| over the corners of a width × height image
/// (pixel centres at integers, so the corners at -0.5 and side - 0.5).
inline double image_corner_radius(const Mat3& K, int width, int height) {
  double r = 0.0;
  for (const double u : {-0.5, width - 0.5}) {
    for (const double v : {-0.5, height - 0.5}) {
      const double y = (v - K(1, 2)) / K(1, 1);
      const double x = (u - K(0, 2) - K(0, 1) * y) / K(0, 0);
      r = std::max(r, std::hypot(x, y));
    }
  }
  return r;
}

/// How the radial map of distortion D covers an image whose farthest pixel
/// lies at the normalised (distorted) radius r_image, sampled in steps of
/// r_image / 2000 up to 10 r_image.
struct RadialCoverage {
  double fold = -1.0;   ///< the undistorted radius where the map stops increasing before r_image; < 0: none
  double reach = -1.0;  ///< the undistorted radius the farthest corner shows; < 0: not within 10 r_image
};

inline RadialCoverage radial_coverage(const std::vector<double>& D, double r_image) {
  const double step = r_image / 2000.0;
  double prev = 0.0;
  for (int i = 1; i <= 20000; ++i) {
    const double r = i * step, d = radial_distortion(D, r);
    if (!(d > prev)) return {r - step, -1.0};
    if (d >= r_image) return {-1.0, r};
    prev = d;
  }
  return {};
}

}  // namespace lct
