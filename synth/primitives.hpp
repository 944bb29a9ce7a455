#pragma once
/// Simple meshes for scene dressing (background plane, distractor arms, the
/// occluding hand), in their own frames, metres.
#include <Eigen/Core>

#include "scenarios/mesh.hpp"

namespace lct::synth {

/// An axis-aligned box centred at the origin with the given full extents.
TriMesh make_box(const Eigen::Vector3f& extents, const Eigen::Vector3f& color);

/// A rectangle in the z = 0 plane, centred at the origin, facing +z, with
/// per-vertex texture coordinates (0,0) at (-w/2, -h/2) ... (1,1) at (w/2, h/2)
/// returned through `uv` (4 vertices).
TriMesh make_plane(float width, float height, const Eigen::Vector3f& color, std::vector<Eigen::Vector2f>* uv);

/// A closed cylinder along +z from z = 0 to z = length, `segments` around.
TriMesh make_cylinder(float radius, float length, int segments, const Eigen::Vector3f& color);

/// Appends `part` to `mesh`, transformed by the rigid motion (R, t).
void append_mesh(TriMesh& mesh, const TriMesh& part, const Eigen::Matrix3f& R, const Eigen::Vector3f& t);

}  // namespace lct::synth
