#pragma once
/// Test helpers for render/: generated meshes (box, cylinder, plane), a
/// crank-like assembly at random non-overlapping poses, and a CPU reference
/// rasteriser built on cv::projectPoints.
#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.hpp"
#include "core/mesh.hpp"
#include "core/types.hpp"

namespace lct::render::test {

/// Axis-aligned box centred at the origin with side lengths `size` (m);
/// 24 vertices with face normals when `with_normals`, 12 triangles.
TriMesh make_box(const Eigen::Vector3f& size, bool with_normals = true);

/// Closed cylinder along z centred at the origin (radius, length in m) with
/// `segments` sides: 4·segments triangles.
TriMesh make_cylinder(float radius, float length, int segments, bool with_normals = true);

/// Square in the z = 0 plane, side `size` (m), normal +z, two triangles.
/// Vertices: (-s,-s), (s,-s), (s,s), (-s,s) with s = size/2.
TriMesh make_square(float size);

/// The rigid motion with rotation R and translation t.
SE3 pose(const Mat3& R, const Vec3& t);

/// Rotation of a uniformly random unit quaternion.
Mat3 random_rotation(std::mt19937& rng);

/// A small crank-like assembly: block, crank disc, crank pin, rod, piston
/// (boxes and cylinders of `segments` sides) at random camera-frame poses in
/// front of the camera whose bounding spheres do not overlap (so no two
/// links interpenetrate), mapped to world through T_world_cam.
struct Assembly {
  std::vector<TriMesh> meshes;  ///< one per link
  std::vector<SE3> T_world_link;
};
Assembly random_assembly(std::mt19937& rng, const SE3& T_world_cam, int segments);

/// Number of triangles of an assembly.
std::size_t num_triangles(const Assembly& assembly);

/// A drawable for the reference: mesh, its pose in the camera frame, id.
struct RefItem {
  const TriMesh* mesh;
  SE3 T_cam_mesh;
  std::uint16_t id;
};

/// CPU reference of the link-id image. Vertices are projected with
/// cv::projectPoints (no distortion) and snapped to the rasteriser's
/// 1/2^subpixel_bits pixel grid as GL does; a pixel is covered when its
/// centre (integer coordinates) is strictly inside a projected triangle;
/// the nearest interpolated camera Z wins. `uncertain` marks pixels whose
/// centre is within edge_margin_px of a projected (snapped) edge, whose
/// coverage changes when a vertex coordinate lies within float rounding of
/// a snapping tie, or (`depth_tie`) where the nearest surface of another
/// link is within depth_tie_rel·Z (float depth resolution is ~1e-7·Z) plus
/// both surfaces' screen-space depth slope times the snap step of the
/// winner's: coincident or intersecting surfaces of two links, where no
/// depth buffer defines the winner.
struct RefImage {
  cv::Mat ids;        ///< CV_16UC1
  cv::Mat depth;      ///< CV_64FC1, camera-frame Z, 0 where empty
  cv::Mat uncertain;  ///< CV_8UC1, 255 where the comparison is not defined
  cv::Mat depth_tie;  ///< CV_8UC1, 255 where two links' surfaces tie in depth
};
RefImage reference_ids(const std::vector<RefItem>& items, const Mat3& K, int width, int height,
                       int subpixel_bits, double edge_margin_px = 1e-3,
                       double depth_tie_rel = 1e-5);

/// Camera of width × height with focal f (px) and principal point (cx, cy).
PinholeCamera make_camera(int width, int height, double f, double cx, double cy,
                          const SE3& T_cam_world);

/// Resident set size of this process, bytes (/proc/self/statm).
long resident_bytes();

}  // namespace lct::render::test
