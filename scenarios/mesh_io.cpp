#include "scenarios/mesh_io.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/scan_formats.hpp"

namespace lct {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw InputError(path.string() + ": " + what);
}

constexpr const char* kExpected = "expected .glb, .gltf, .obj, .ply or .stl";

}  // namespace

std::string mesh_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return ext;
}

std::string read_mesh_bytes(const std::filesystem::path& path) {
  return read_file_bounded(path, static_cast<std::uintmax_t>(limits::kMaxMeshFileBytes), [&](const FileRefusal& r) {
    switch (r.kind) {
      case FileRefusal::kMissing: fail(path, std::string("mesh file does not exist (") + kExpected + " file)");
      case FileRefusal::kNotRegular: fail(path, "not a regular file (expected a mesh file, not a device, folder or pipe)");
      case FileRefusal::kTooLarge:
        fail(path, std::to_string(r.size) + " bytes (expected at most " + std::to_string(limits::kMaxMeshFileBytes) + " bytes per mesh file)");
      case FileRefusal::kCannotOpen: break;
    }
    fail(path, "cannot open the file for reading (expected a readable file)");
  });
}

TriMesh load_mesh(const std::filesystem::path& path, cv::Mat* texture) {
  const std::string ext = mesh_extension(path);
  if (ext == ".glb" || ext == ".gltf") return load_gltf_mesh(path, texture);
  if (texture) texture->release();
  if (ext == ".obj") return load_obj_mesh(path);
  if (ext == ".ply") return load_ply_mesh(path);
  if (ext == ".stl") return load_stl_mesh(path);
  fail(path, "unsupported mesh extension '" + path.extension().string() + "' (" + kExpected + ")");
}

void check_writable_mesh_path(const std::filesystem::path& path) {
  const std::string ext = mesh_extension(path);
  if (ext != ".glb" && ext != ".ply")
    fail(path, "cannot write a mesh as '" + path.extension().string() + "' (expected .glb or .ply)");
}

void save_mesh(const TriMesh& mesh, const std::filesystem::path& path, const cv::Mat& texture) {
  check_writable_mesh_path(path);
  if (mesh_extension(path) == ".glb") return save_mesh_glb(mesh, path, texture);
  return save_mesh_ply(mesh, path);
}

std::vector<std::filesystem::path> mesh_dependencies(const std::filesystem::path& path) {
  const std::string ext = mesh_extension(path);
  if (ext == ".glb" || ext == ".gltf") return gltf_dependencies(path);
  return {};
}

bool MeshTransform::is_identity() const {
  return scale == Eigen::Vector3d::Ones() && rotation_rpy_deg.isZero(0.0) && translation_m.isZero(0.0);
}

Eigen::Affine3d MeshTransform::matrix() const {
  const Eigen::Matrix3d R = rotation_from_rpy(rotation_rpy_deg * (M_PI / 180.0));
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() = R * scale.asDiagonal();
  T.translation() = translation_m;
  return T;
}

void apply_mesh_transform(const MeshTransform& t, TriMesh& mesh) {
  if (t.is_identity()) return;
  const Eigen::Affine3d T = t.matrix();
  const Eigen::Matrix3d normal_matrix = T.linear().inverse().transpose();
  for (Eigen::Vector3f& p : mesh.positions) p = (T * p.cast<double>()).cast<float>();
  for (Eigen::Vector3f& n : mesh.normals) {
    const Eigen::Vector3d q = normal_matrix * n.cast<double>();
    const double len = q.norm();
    n = (len > 0 ? Eigen::Vector3d(q / len) : Eigen::Vector3d::UnitZ()).cast<float>();
  }
}

}  // namespace lct
