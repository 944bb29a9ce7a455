#pragma once
/// glTF 2.0 (.glb / .gltf) mesh I/O through tinygltf.
#include <filesystem>

#include "core/mesh.hpp"

namespace lct {

/// Loads every triangle primitive of the default scene (all scenes' root nodes
/// when none is marked default) into one TriMesh: node transforms (matrix or
/// TRS, composed down the node tree) are applied to positions and normals;
/// normals are computed (area-weighted vertex normals) when a primitive has
/// none; base_color is the first material's baseColorFactor (RGB, linear).
/// Throws InputError naming the file when it does not load, holds no
/// triangles, or has non-finite or unsupported data.
TriMesh load_mesh(const std::filesystem::path& path);

/// Writes `mesh` as a binary glTF (.glb): one node, one mesh, one primitive
/// with POSITION, NORMAL (when present) and uint32 indices, and a material
/// whose baseColorFactor is base_color. Written to a temporary name, then
/// renamed. Throws std::runtime_error on failure, InputError on an invalid mesh.
void save_mesh_glb(const TriMesh& mesh, const std::filesystem::path& path);

/// Replaces mesh.normals with area-weighted vertex normals (unit; a vertex of
/// only degenerate triangles gets (0, 0, 1)).
void compute_vertex_normals(TriMesh& mesh);

/// Throws InputError("<what>: ...") when the mesh has no triangles, an index
/// out of range, non-finite positions, or normals of the wrong count.
void check_mesh(const TriMesh& mesh, const std::string& what);

}  // namespace lct
