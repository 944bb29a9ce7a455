#pragma once
/// The scan formats, read by lctrack itself: Wavefront OBJ, Stanford PLY
/// (ascii and binary) and STL (ascii and binary). Each returns one TriMesh
/// in the file's own unit, triangulated, identical vertices joined, normals
/// computed when the file has none; every count and index is checked against
/// the file and the mesh limits, and a malformed file is an InputError
/// naming it and what was expected. load_mesh (scenarios/mesh_io.hpp) is the
/// entry point that picks one by extension.
#include <filesystem>

#include "core/mesh.hpp"

namespace lct {

TriMesh load_obj_mesh(const std::filesystem::path& path);
TriMesh load_ply_mesh(const std::filesystem::path& path);
TriMesh load_stl_mesh(const std::filesystem::path& path);

/// Merges vertices with the same position, normal and texture coordinates
/// (bit for bit; normals and texture coordinates when there is one per
/// vertex), as every reader here does last: a texture seam (one position,
/// two texture coordinates) stays two vertices.
void join_identical_vertices(TriMesh& mesh);

/// Writes `mesh` as a binary little-endian PLY: float x, y, z (and nx, ny, nz
/// when the mesh has normals) per vertex, one uchar-counted int list per
/// triangle (texture coordinates are not written). Written to a temporary name, then renamed. Throws InputError on
/// an invalid mesh (check_mesh), std::runtime_error naming the file on a
/// write failure.
void save_mesh_ply(const TriMesh& mesh, const std::filesystem::path& path);

}  // namespace lct
