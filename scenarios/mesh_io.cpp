#include "scenarios/mesh_io.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <cstring>
#include <memory>
#include <sstream>

#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "core/error.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"

namespace lct {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw InputError(path.string() + ": " + what);
}

constexpr const char* kExpected = "expected .glb, .gltf, .obj, .ply or .stl";

/// The file system assimp sees: nothing. The mesh itself is handed over in
/// memory (read_mesh_bytes checked it), so a file that names another one (an
/// OBJ's mtllib, whose materials we do not use) cannot make assimp read
/// anything else; the OBJ reader goes on without its .mtl.
class NoFilesIOSystem : public Assimp::IOSystem {
 public:
  bool Exists(const char*) const override { return false; }
  char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char*, const char*) override { return nullptr; }
  void Close(Assimp::IOStream* stream) override { delete stream; }
};

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return e;
}

/// The byte size of a PLY scalar type, 0 for an unknown name.
int ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

/// Checks a PLY file's header against the format's grammar, and its element
/// counts against the bytes (binary) or lines (ascii) that follow, before
/// assimp sees it: assimp 5.2's PLY reader crashes (SIGSEGV) on a mangled
/// header (fuzzing found "element" run into "@@@...ent vertex 3") and
/// trusts the counts. Throws InputError naming the file and the line.
void check_ply(const std::filesystem::path& path, const std::string& bytes) {
  const std::size_t end = bytes.find("end_header");
  if (end == std::string::npos || end > 65536) fail(path, "not a loadable PLY file: no end_header line in the first 64 KiB");
  std::size_t body = bytes.find('\n', end);
  body = body == std::string::npos ? bytes.size() : body + 1;
  std::istringstream in(bytes.substr(0, end));
  std::string line;
  int n = 0;
  bool binary = false;
  long long instances = 0;    // element instances in all
  long long min_bytes = 0;    // the least bytes a binary body holds
  bool in_element = false;
  const auto bad = [&](const std::string& expected) {
    fail(path, "not a loadable PLY file: header line " + std::to_string(n) + ": expected " + expected);
  };
  long long count = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string w0, w1, w2, w3, extra;
    words >> w0 >> w1 >> w2 >> w3;
    if (n == 1) {
      if (line != "ply") bad("'ply'");
      continue;
    }
    if (n == 2) {
      if (w0 != "format" || (w1 != "ascii" && w1 != "binary_little_endian" && w1 != "binary_big_endian") || w2 != "1.0" || !w3.empty()) {
        bad("'format ascii|binary_little_endian|binary_big_endian 1.0'");
      }
      binary = w1 != "ascii";
      continue;
    }
    if (w0 == "comment" || w0 == "obj_info" || w0.empty()) continue;
    if (w0 == "element") {
      words >> extra;
      if (w1.empty() || w2.empty() || !w3.empty() || w2.size() > 10 || w2.find_first_not_of("0123456789") != std::string::npos) {
        bad("'element NAME COUNT'");
      }
      count = std::stoll(w2);
      if (count > limits::kMaxMeshTriangles) bad("at most " + std::to_string(limits::kMaxMeshTriangles) + " instances of an element");
      instances += count;
      in_element = true;
      continue;
    }
    if (w0 == "property") {
      if (!in_element) bad("an element before its properties");
      if (w1 == "list") {
        words >> extra;
        if (ply_type_size(w2) == 0 || ply_type_size(w3) == 0 || extra.empty()) bad("'property list COUNT_TYPE ITEM_TYPE NAME'");
        min_bytes += count * ply_type_size(w2);  // a list holds at least its count
      } else {
        if (ply_type_size(w1) == 0 || w2.empty() || !w3.empty()) bad("'property TYPE NAME' with a PLY scalar type");
        min_bytes += count * ply_type_size(w1);
      }
      continue;
    }
    bad("comment, obj_info, element, property or end_header");
  }
  if (n < 2) fail(path, "not a loadable PLY file: expected the lines 'ply' and 'format ...' first");
  const long long rest = static_cast<long long>(bytes.size() - body);
  if (binary && min_bytes > rest) {
    fail(path, "not a loadable PLY file: its elements need at least " + std::to_string(min_bytes) + " bytes after the header, the file has " +
                   std::to_string(rest));
  }
  if (!binary) {
    long long lines = 0;
    for (std::size_t i = body; i < bytes.size(); ++i) lines += bytes[i] == '\n';
    if (bytes.size() > body && bytes.back() != '\n') ++lines;
    if (instances > lines) {
      fail(path, "not a loadable PLY file: its elements need " + std::to_string(instances) + " lines after the header, the file has " +
                     std::to_string(lines));
    }
  }
}

/// A binary STL's triangle count against its size (84 + 50 bytes per
/// triangle), before assimp trusts it.
void check_binary_stl(const std::filesystem::path& path, const std::string& bytes) {
  if (bytes.size() >= 5 && bytes.compare(0, 5, "solid") == 0) return;  // ascii STL
  if (bytes.size() < 84) fail(path, "not a loadable STL file: " + std::to_string(bytes.size()) + " bytes (a binary STL has at least 84)");
  std::uint32_t triangles = 0;
  std::memcpy(&triangles, bytes.data() + 80, 4);  // little-endian, as the format says (and x86)
  if (84 + 50ull * triangles > bytes.size()) {
    fail(path, "not a loadable STL file: its header counts " + std::to_string(triangles) + " triangles, " + std::to_string(84 + 50ull * triangles) +
                   " bytes, the file has " + std::to_string(bytes.size()));
  }
}

/// Merges vertices with the same position and normal (bit for bit): an STL
/// or a triangle soup gives every triangle its own three.
void join_identical_vertices(TriMesh& mesh) {
  struct Key {
    std::array<float, 6> v;
    bool operator==(const Key& o) const { return std::memcmp(v.data(), o.v.data(), sizeof(v)) == 0; }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::size_t h = 1469598103934665603ull;
      const auto* b = reinterpret_cast<const unsigned char*>(k.v.data());
      for (std::size_t i = 0; i < sizeof(k.v); ++i) h = (h ^ b[i]) * 1099511628211ull;
      return h;
    }
  };
  const bool normals = mesh.normals.size() == mesh.positions.size();
  std::unordered_map<Key, std::uint32_t, Hash> index;
  index.reserve(mesh.positions.size());
  std::vector<std::uint32_t> remap(mesh.positions.size());
  TriMesh out;
  out.base_color = mesh.base_color;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    Key key{};
    for (int c = 0; c < 3; ++c) key.v[static_cast<std::size_t>(c)] = mesh.positions[i][c];
    if (normals) for (int c = 0; c < 3; ++c) key.v[static_cast<std::size_t>(3 + c)] = mesh.normals[i][c];
    const auto [it, added] = index.emplace(key, static_cast<std::uint32_t>(out.positions.size()));
    if (added) {
      out.positions.push_back(mesh.positions[i]);
      if (normals) out.normals.push_back(mesh.normals[i]);
    }
    remap[i] = it->second;
  }
  out.indices.reserve(mesh.indices.size());
  for (const std::uint32_t idx : mesh.indices) out.indices.push_back(remap[idx]);
  mesh = std::move(out);
}

/// OBJ, PLY and STL through assimp: triangulated, identical vertices joined,
/// points and lines dropped, the data structure validated (indices in
/// range), node transforms applied.
TriMesh load_assimp_mesh(const std::filesystem::path& path, const std::string& ext) {
  const std::string bytes = read_mesh_bytes(path);
  if (ext == ".ply") check_ply(path, bytes);
  if (ext == ".stl") check_binary_stl(path, bytes);
  Assimp::Importer importer;
  importer.SetIOHandler(new NoFilesIOSystem);  // the importer owns it
  // No post-processing: assimp 5.2's steps abort the process on a face
  // index out of range (fuzzing found it), so indices are checked, polygons
  // triangulated and identical vertices joined here.
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0, ext.c_str() + 1);
  const std::string format = ext == ".obj" ? "Wavefront OBJ" : ext == ".ply" ? "PLY" : "STL";
  if (!scene) fail(path, "not a loadable " + format + " file: " + importer.GetErrorString());
  if (!scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) fail(path, "the " + format + " file holds no triangle mesh (expected at least one triangle)");

  // Counts first: nothing is copied from a mesh beyond the limits.
  long long vertices = 0, triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    vertices += scene->mMeshes[m]->mNumVertices;
    triangles += scene->mMeshes[m]->mNumFaces;
  }
  if (vertices > limits::kMaxMeshVertices || triangles > limits::kMaxMeshTriangles) {
    fail(path, std::to_string(vertices) + " vertices and " + std::to_string(triangles) + " triangles (expected at most " +
                   std::to_string(limits::kMaxMeshVertices) + " and " + std::to_string(limits::kMaxMeshTriangles) + ")");
  }

  TriMesh mesh;
  struct Pending {
    const aiNode* node;
    Eigen::Matrix4d parent;
  };
  std::vector<Pending> stack{{scene->mRootNode, Eigen::Matrix4d::Identity()}};
  while (!stack.empty()) {  // assimp builds the node tree itself: no cycles
    const Pending item = stack.back();
    stack.pop_back();
    const Eigen::Matrix4d M = item.parent * to_eigen(item.node->mTransformation);
    if (!M.allFinite()) fail(path, "non-finite node transform");
    const Eigen::Matrix3d normal_matrix = M.topLeftCorner<3, 3>().inverse().transpose();
    for (unsigned i = 0; i < item.node->mNumMeshes; ++i) {
      const aiMesh* am = scene->mMeshes[item.node->mMeshes[i]];
      if (!(am->mPrimitiveTypes & (aiPrimitiveType_TRIANGLE | aiPrimitiveType_POLYGON))) continue;  // points, lines
      TriMesh part;
      bool normals_ok = am->HasNormals();
      for (unsigned v = 0; v < am->mNumVertices; ++v) {
        const aiVector3D& p = am->mVertices[v];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
          fail(path, "vertex " + std::to_string(v) + " has a non-finite coordinate (expected finite numbers)");
        }
        part.positions.emplace_back((M * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>().cast<float>());
        if (normals_ok) {
          const aiVector3D& n = am->mNormals[v];
          const Eigen::Vector3d q = normal_matrix * Eigen::Vector3d(n.x, n.y, n.z);
          if (!q.allFinite() || q.norm() == 0.0) {
            normals_ok = false;  // recomputed below
          } else {
            part.normals.emplace_back(q.normalized().cast<float>());
          }
        }
      }
      if (!normals_ok) part.normals.clear();
      for (unsigned f = 0; f < am->mNumFaces; ++f) {
        const aiFace& face = am->mFaces[f];
        if (face.mNumIndices < 3) continue;  // a point or a line
        for (unsigned k = 0; k < face.mNumIndices; ++k) {
          if (face.mIndices[k] >= am->mNumVertices) {
            fail(path, "face " + std::to_string(f) + " uses vertex " + std::to_string(face.mIndices[k]) + " of " +
                           std::to_string(am->mNumVertices) + " (expected indices in range)");
          }
        }
        for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {  // a fan: OBJ's convex polygons
          part.indices.push_back(face.mIndices[0]);
          part.indices.push_back(face.mIndices[k]);
          part.indices.push_back(face.mIndices[k + 1]);
        }
        if (part.indices.size() > 3 * static_cast<std::size_t>(limits::kMaxMeshTriangles)) {
          fail(path, "more than " + std::to_string(limits::kMaxMeshTriangles) + " triangles");
        }
      }
      if (M.topLeftCorner<3, 3>().determinant() < 0) {  // a mirroring transform flips the winding
        for (std::size_t t = 0; t + 2 < part.indices.size(); t += 3) std::swap(part.indices[t + 1], part.indices[t + 2]);
      }
      join_identical_vertices(part);  // before normals are computed from the shared vertices
      check_mesh(part, path.string());  // indices in range before normals are computed from them
      if (part.normals.empty()) compute_vertex_normals(part);
      const auto offset = static_cast<std::uint32_t>(mesh.positions.size());
      mesh.positions.insert(mesh.positions.end(), part.positions.begin(), part.positions.end());
      mesh.normals.insert(mesh.normals.end(), part.normals.begin(), part.normals.end());
      for (std::uint32_t idx : part.indices) mesh.indices.push_back(idx + offset);
    }
    for (unsigned c = item.node->mNumChildren; c-- > 0;) stack.push_back({item.node->mChildren[c], M});
  }
  check_mesh(mesh, path.string());
  return mesh;
}

}  // namespace

std::string mesh_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return ext;
}

std::string read_mesh_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, std::string("mesh file does not exist (") + kExpected + " file)");
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "not a regular file (expected a mesh file, not a device, folder or pipe)");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, "cannot read the file size: " + ec.message());
  if (size > static_cast<std::uintmax_t>(limits::kMaxMeshFileBytes)) {
    fail(path, std::to_string(size) + " bytes (expected at most " + std::to_string(limits::kMaxMeshFileBytes) + " bytes per mesh file)");
  }
  return read_text_file(path);
}

TriMesh load_mesh(const std::filesystem::path& path) {
  const std::string ext = mesh_extension(path);
  if (ext == ".glb" || ext == ".gltf") return load_gltf_mesh(path);
  if (ext == ".obj" || ext == ".ply" || ext == ".stl") return load_assimp_mesh(path, ext);
  fail(path, "unsupported mesh extension '" + path.extension().string() + "' (" + kExpected + ")");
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
  constexpr double kDeg = M_PI / 180.0;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(rotation_rpy_deg.z() * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rotation_rpy_deg.y() * kDeg, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rotation_rpy_deg.x() * kDeg, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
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
