#pragma once
/// glTF 2.0 (.glb / .gltf) mesh I/O through tinygltf. Read any mesh file
/// through load_mesh (scenarios/mesh_io.hpp), which dispatches here.
#include <filesystem>
#include <string>
#include <vector>

#include "core/mesh.hpp"

namespace lct {

/// Loads every triangle primitive of the default scene (all scenes' root nodes
/// when none is marked default) into one TriMesh: node transforms (matrix or
/// TRS, composed down the node tree) are applied to positions and normals;
/// normals are computed (area-weighted vertex normals) when a primitive has
/// none; base_color is the first material's baseColorFactor (RGB, linear).
/// Accessors may be sparse (the substitution applied, every range checked).
/// External buffers and images (a .gltf beside its .bin) are read relative
/// to the file's folder; a URI that is absolute, leaves that folder ('..',
/// or a symbolic link out of it) or names no regular file (/dev/zero) is
/// refused before anything is read, and tinygltf can open no other file.
/// Throws InputError naming the file when it does not load, holds no
/// triangles, or has non-finite or unsupported data.
TriMesh load_gltf_mesh(const std::filesystem::path& path);

/// The external files of a glTF (buffers and images, checked as
/// load_gltf_mesh checks them), relative to its folder, decoded from their
/// URIs, each once.
std::vector<std::filesystem::path> gltf_dependencies(const std::filesystem::path& path);

/// Writes `mesh` as a binary glTF (.glb): one node, one mesh, one primitive
/// with POSITION, NORMAL (when present) and uint32 indices, and a material
/// whose baseColorFactor is base_color. Written to a temporary name, then
/// renamed. Throws std::runtime_error on failure, InputError on an invalid mesh.
void save_mesh_glb(const TriMesh& mesh, const std::filesystem::path& path);

/// Replaces mesh.normals with area-weighted vertex normals (unit; a vertex of
/// only degenerate triangles gets (0, 0, 1)).
void compute_vertex_normals(TriMesh& mesh);

/// Throws InputError("<what>: ...") when the mesh has no triangles, more
/// vertices or triangles than the mesh limits (scenarios/input_limits.hpp),
/// an index out of range, non-finite positions, or normals of the wrong count.
void check_mesh(const TriMesh& mesh, const std::string& what);

}  // namespace lct
