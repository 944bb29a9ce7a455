#pragma once
/// Whether back-face culling is exact for a mesh.
///
/// Culling a triangle that faces away from the camera changes nothing in a
/// depth-tested image when every ray from the camera meets a front face
/// first. That holds for a surface made of closed, consistently oriented,
/// outward-facing parts (their union may overlap) seen from outside all of
/// them and not cut by the near plane: a ray from outside enters some part
/// before it can leave one. Open shells (the cut-open engine block, a scan
/// with holes), inverted or non-manifold meshes fail the test and are drawn
/// two-sided.
#include "core/mesh.hpp"

namespace lct::render {

/// True when, after welding vertices at bit-identical positions and
/// ignoring zero-area triangles, the mesh splits into parts that are each
/// closed, consistently wound and enclose a positive volume (counter-
/// clockwise seen from outside, as TriMesh says). Triangles belong to one
/// part across an edge used exactly once in each direction; parts may touch
/// along shared edges (used twice each way) and may overlap. Each part must
/// use every edge as often forwards as backwards.
///
/// The parts are assumed embedded (not passing through themselves), as
/// generated and CAD meshes are: a part folded through itself can pass this
/// test and still have regions that culling gets wrong. The check runs once
/// per upload; it sorts positions and edge uses (BENCHMARKS.md: time and
/// memory per triangle).
bool is_closed_outward(const TriMesh& mesh);

}  // namespace lct::render
