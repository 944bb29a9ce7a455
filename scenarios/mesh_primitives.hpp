#pragma once
/// Solid primitives appended to a TriMesh (metres; outward
/// counter-clockwise triangles with per-face-group normals): the seed meshes of
/// lctrack-meshgen and the dressing of synth (arms, the occluding hand).
#include <vector>

#include "core/mesh.hpp"
#include "core/types.hpp"

namespace lct::meshgen {

/// Closed cylinder from a to b (caps included), `segments` ≥ 3 around.
void add_cylinder(TriMesh& mesh, const Vec3& a, const Vec3& b, double radius, int segments);

/// Annular sector (a tube cut open) from a to b between two radii, over the
/// angles [arc0, arc1] (rad) measured from `reference` (perpendicular to b − a)
/// towards (b − a) × reference; closed by end and cut faces.
void add_tube(TriMesh& mesh, const Vec3& a, const Vec3& b, double inner_radius, double outer_radius,
              int segments, double arc0, double arc1, const Vec3& reference);

/// Sphere (latitude-longitude, smooth normals) with `segments` >= 3 around
/// and segments / 2 (at least 2) bands from pole to pole.
void add_sphere(TriMesh& mesh, const Vec3& center, double radius, int segments);

/// Box with centre, full size (m) and orientation R (columns: box axes).
void add_box(TriMesh& mesh, const Vec3& center, const Vec3& size, const Mat3& R = Mat3::Identity());

/// Plate whose outline is the convex hull of circles (centre, radius) lying in
/// the plane through `origin` spanned by u, v (unit, orthogonal); extruded by
/// ± thickness/2 along u × v. Circles sampled with `segments` points each.
void add_hull_plate(TriMesh& mesh, const Vec3& origin, const Vec3& u, const Vec3& v,
                    const std::vector<Eigen::Vector3d>& circles_uvr, double thickness, int segments);

/// A bar with rounded ends (stadium plate) from a to b, width across, extruded
/// ± thickness/2 along `normal` (perpendicular to b − a).
void add_bar(TriMesh& mesh, const Vec3& a, const Vec3& b, double width, double thickness,
             const Vec3& normal, int segments);

/// Web: convex hull of a circle of radius ra at a and radius rb at b (a crank web).
void add_web(TriMesh& mesh, const Vec3& a, double ra, const Vec3& b, double rb, double thickness,
             const Vec3& normal, int segments);

}  // namespace lct::meshgen
