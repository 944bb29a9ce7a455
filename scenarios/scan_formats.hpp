#pragma once
/// The scan formats, read by lctrack itself: Wavefront OBJ, Stanford PLY
/// (ascii and binary) and STL (ascii and binary). Each returns one TriMesh
/// in the file's own unit, triangulated, identical vertices joined, normals
/// computed when the file has none; every count and index is checked against
/// the file and the mesh limits, and a malformed file is an InputError
/// naming it and what was expected. load_mesh (scenarios/mesh_io.hpp) is the
/// entry point that picks one by extension.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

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

/// 8-bit sRGB colour of one vertex (PLY's uchar red, green, blue).
using VertexColor = std::array<std::uint8_t, 3>;

/// The bytes of `mesh` as a binary little-endian PLY: float x, y, z (and nx,
/// ny, nz when the mesh has normals; uchar red, green, blue when `colors`
/// is not empty, one per vertex) per vertex, one uchar-counted int list per
/// triangle (texture coordinates are not written). `what` names the mesh in
/// the messages. Throws InputError on an invalid mesh (check_mesh) or a
/// colour count other than 0 or one per vertex.
std::string encode_mesh_ply(const TriMesh& mesh, const std::string& what,
                            const std::vector<VertexColor>& colors = {});

/// Writes encode_mesh_ply's bytes to a temporary name, then renames them to
/// `path`. Throws as encode_mesh_ply does, std::runtime_error naming the
/// file on a write failure.
void save_mesh_ply(const TriMesh& mesh, const std::filesystem::path& path,
                   const std::vector<VertexColor>& colors = {});

}  // namespace lct
