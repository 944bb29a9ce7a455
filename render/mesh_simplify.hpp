#pragma once
/// Coarse stand-ins of meshes for renders at a low resolution (the tracker's
/// re-detection scoring draws 4x smaller silhouettes of dozens of
/// hypotheses): vertex clustering on a grid (Rossignac and Borrel). Every
/// vertex moves to the mean of its grid cell's vertices, so by less than a
/// cell's diagonal, and triangles whose corners share a cell are dropped.
/// A dense scanned model (tens of thousands of triangles) drawn at a few
/// millimetres a pixel keeps its silhouette to a fraction of a pixel with a
/// small fraction of its triangles.
#include "core/mesh.hpp"

namespace lct::render {

/// `mesh` clustered on a grid of `cell_m`-sided cubes (metres) anchored at
/// its bounding box's minimum corner. Positions and indices only: normals,
/// texture coordinates are left out (flat shading, untextured), base_color
/// is kept. cell_m <= 0 or not finite, an empty mesh or an index out of
/// range (the renderer refuses it): a copy of `mesh`.
/// A cell too small for the grid's 2^21 cells per axis is enlarged to fit.
TriMesh cluster_vertices(const TriMesh& mesh, float cell_m);

}  // namespace lct::render
