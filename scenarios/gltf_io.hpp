#pragma once
/// glTF 2.0 (.glb / .gltf) mesh I/O through tinygltf. Read any mesh file
/// through load_mesh (scenarios/mesh_io.hpp), which dispatches here.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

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
/// Base colour textures: when the triangle primitives' materials have a
/// pbrMetallicRoughness.baseColorTexture, its TEXCOORD_n (float, or
/// normalized unsigned byte / short) becomes mesh.texcoords and its image
/// (from a buffer view, a data: URI or a checked file beside the .gltf; PNG
/// or JPEG, sides 1..limits::kMaxImageSide, checked in the header before
/// decoding) is stored in `*texture` (CV_8UC3 BGR, sRGB as glTF has it; an
/// empty Mat for an untextured file) when `texture` is given; base_color is
/// then the factor the texture is multiplied by. A file is textured wholly
/// or not at all, with one image: several images, textured and untextured
/// primitives mixed, an extension on the texture (KHR_texture_transform,
/// ...) and coordinates outside [0, 1] under a non-repeating sampler are
/// refused (a link is drawn with one texture, repeating). A sampler's
/// filters are not kept (render/ filters linearly, mipmapped), nor alpha.
/// Throws InputError naming the file when it does not load, holds no
/// triangles, or has non-finite or unsupported data (for a texture image:
/// its glTF path, e.g. images[0], and what was expected).
TriMesh load_gltf_mesh(const std::filesystem::path& path, cv::Mat* texture = nullptr);

/// The external files of a glTF (buffers and images, checked as
/// load_gltf_mesh checks them), relative to its folder, decoded from their
/// URIs, each once.
std::vector<std::filesystem::path> gltf_dependencies(const std::filesystem::path& path);

/// Writes `mesh` as a binary glTF (.glb): one node, one mesh, one primitive
/// with POSITION, NORMAL (when present), TEXCOORD_0 (with a texture) and
/// uint32 indices, and a material whose baseColorFactor is base_color and
/// whose baseColorTexture is `texture` (CV_8UC3 BGR, embedded as PNG; empty:
/// none). Written to a temporary name, then renamed. Throws
/// std::runtime_error on failure, InputError on an invalid mesh (also
/// texcoords without a texture, or a texture without texcoords).
void save_mesh_glb(const TriMesh& mesh, const std::filesystem::path& path, const cv::Mat& texture = cv::Mat());

/// Replaces mesh.normals with area-weighted vertex normals (unit; a vertex of
/// only degenerate triangles gets (0, 0, 1)).
void compute_vertex_normals(TriMesh& mesh);

/// Throws InputError("<what>: ...") when the mesh has no triangles, more
/// vertices or triangles than the mesh limits (scenarios/input_limits.hpp),
/// an index out of range, non-finite positions, or normals or texture
/// coordinates of the wrong count (or non-finite ones).
void check_mesh(const TriMesh& mesh, const std::string& what);

}  // namespace lct
