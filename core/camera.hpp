#pragma once
/// Ideal (undistorted) pinhole camera with OpenCV's conventions: x right,
/// y down, z forward; pixel (0, 0) is the centre of the top-left pixel.
/// Lens distortion is handled at the image level (OpenCV) outside core/.
#include <cstddef>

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

}  // namespace lct
