#pragma once
/// Mesh files: the one entry point that reads any supported mesh format, the
/// files a mesh needs besides itself, and a mechanism link's mesh transform.
///
/// Formats, chosen by the file's extension (case-insensitive):
///   .glb, .gltf   glTF 2.0 through tinygltf (scenarios/gltf_io.hpp): node
///                 transforms, base colour and base colour texture,
///                 external buffers and images beside the file
///   .obj          Wavefront OBJ, read by lctrack (geometry only: v, vn, f;
///                 an .mtl is never read)
///   .ply          Stanford PLY, ASCII or binary, read by lctrack
///   .stl          STL, ASCII or binary, read by lctrack
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/mesh.hpp"

namespace lct {

/// Loads a mesh file into one TriMesh (triangulated, identical vertices
/// joined, normals computed when the file has none). Positions are in the
/// file's own unit: a link's MeshTransform scales them to metres. Throws
/// InputError naming the file and what was expected when it is missing, not
/// a regular file, of an unsupported extension, unreadable, empty, beyond the
/// mesh limits (scenarios/input_limits.hpp) or has non-finite coordinates.
/// A textured glTF's texture image (load_gltf_mesh) goes to `*texture` when
/// given (an empty Mat for an untextured mesh; the image is checked either way).
TriMesh load_mesh(const std::filesystem::path& path, cv::Mat* texture = nullptr);

/// Writes `mesh` in the format of `path`'s extension (case-insensitive):
/// .glb (save_mesh_glb, with `texture` when the mesh has texture
/// coordinates) or .ply (binary, save_mesh_ply: no texture coordinates, no
/// texture). Throws InputError naming the file for any other extension or
/// an invalid mesh.
void save_mesh(const TriMesh& mesh, const std::filesystem::path& path, const cv::Mat& texture = cv::Mat());

/// Throws save_mesh's InputError for a path it cannot write (an extension
/// other than .glb or .ply), before anything is read or written.
void check_writable_mesh_path(const std::filesystem::path& path);

/// The files `path` needs besides itself, relative to its folder, in the
/// form the file names them (a .gltf's external buffers and images); empty
/// for a self-contained file (.glb without external URIs, OBJ, PLY, STL).
/// Throws InputError as load_mesh does for a name that is absolute, leaves
/// the mesh's folder or is not a regular file.
std::vector<std::filesystem::path> mesh_dependencies(const std::filesystem::path& path);

/// The bytes of a file a mesh is read from (the mesh, a glTF's external
/// buffer or image). Throws InputError naming the file unless it is a
/// regular file (a device such as /dev/zero is refused, also behind a
/// symbolic link) of at most limits::kMaxMeshFileBytes.
std::string read_mesh_bytes(const std::filesystem::path& path);

/// The lower-case extension of `path` (".glb" for "BOX.GLB").
std::string mesh_extension(const std::filesystem::path& path);

/// The placement of a mesh file's coordinates in its link's frame, applied
/// at load time: p_link = translation_m + R · diag(scale) · p_file, with
/// R = Rz(yaw) Ry(pitch) Rx(roll) of rotation_rpy_deg (as a pose's rpy_deg).
/// scale converts the file's unit to metres (0.001 for a scan in mm).
struct MeshTransform {
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< per axis, > 0
  Eigen::Vector3d rotation_rpy_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();

  bool is_identity() const;
  /// The affine map file coordinates -> link frame (metres).
  Eigen::Affine3d matrix() const;
  bool operator==(const MeshTransform&) const = default;
};

/// Applies `t` to the positions, and its inverse transpose to the normals
/// (renormalised), of `mesh` (texture coordinates stay as they are).
void apply_mesh_transform(const MeshTransform& t, TriMesh& mesh);

}  // namespace lct
