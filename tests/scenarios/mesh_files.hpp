#pragma once
/// Writers of the mesh formats other tools produce (OBJ, PLY ascii/binary,
/// STL ascii/binary, glTF with an external .bin), for the tests of
/// scenarios/mesh_io: real files, written byte by byte as the formats say.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/mesh.hpp"

namespace lct::test {

inline void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

template <typename T>
void append_raw(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

/// OBJ, one "f" per triangle (1-based), or quads when `quads` and the mesh
/// is made of triangle pairs (a, b, c), (a, c, d) as add_box writes them.
inline std::string obj_text(const TriMesh& m, bool quads, const std::string& header = "") {
  std::ostringstream os;
  os.precision(9);
  os << header;
  for (const auto& p : m.positions) os << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (std::size_t t = 0; t + 2 < m.indices.size(); t += quads ? 6 : 3) {
    os << "f " << m.indices[t] + 1 << ' ' << m.indices[t + 1] + 1 << ' ' << m.indices[t + 2] + 1;
    if (quads) os << ' ' << m.indices[t + 5] + 1;
    os << '\n';
  }
  return os.str();
}

inline std::string ply_header(const TriMesh& m, const char* format) {
  std::ostringstream os;
  os << "ply\nformat " << format << " 1.0\ncomment written by lctrack's tests\nelement vertex " << m.positions.size()
     << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.num_triangles()
     << "\nproperty list uchar int vertex_indices\nend_header\n";
  return os.str();
}

inline std::string ply_ascii(const TriMesh& m) {
  std::ostringstream os;
  os.precision(9);
  os << ply_header(m, "ascii");
  for (const auto& p : m.positions) os << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (std::size_t t = 0; t < m.indices.size(); t += 3) os << "3 " << m.indices[t] << ' ' << m.indices[t + 1] << ' ' << m.indices[t + 2] << '\n';
  return os.str();
}

inline std::string ply_binary(const TriMesh& m) {
  std::string out = ply_header(m, "binary_little_endian");
  for (const auto& p : m.positions)
    for (int k = 0; k < 3; ++k) append_raw<float>(out, p[k]);
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    append_raw<std::uint8_t>(out, 3);
    for (int k = 0; k < 3; ++k) append_raw<std::int32_t>(out, static_cast<std::int32_t>(m.indices[t + static_cast<std::size_t>(k)]));
  }
  return out;
}

inline Eigen::Vector3f face_normal(const TriMesh& m, std::size_t t) {
  const Eigen::Vector3f a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
  return (b - a).cross(c - a).normalized();
}

inline std::string stl_ascii(const TriMesh& m) {
  std::ostringstream os;
  os.precision(9);
  os << "solid box\n";
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const Eigen::Vector3f n = face_normal(m, t);
    os << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& p = m.positions[m.indices[t + static_cast<std::size_t>(k)]];
      os << "   vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    os << "  endloop\n endfacet\n";
  }
  os << "endsolid box\n";
  return os.str();
}

inline std::string stl_binary(const TriMesh& m) {
  std::string out(80, ' ');
  out.replace(0, 21, "binary STL from tests");  // must not start with "solid"
  append_raw<std::uint32_t>(out, static_cast<std::uint32_t>(m.num_triangles()));
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const Eigen::Vector3f n = face_normal(m, t);
    for (int k = 0; k < 3; ++k) append_raw<float>(out, n[k]);
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) append_raw<float>(out, m.positions[m.indices[t + static_cast<std::size_t>(v)]][k]);
    append_raw<std::uint16_t>(out, 0);
  }
  return out;
}

/// A .gltf whose buffer (positions, then uint32 indices) is the external
/// file `bin_uri` (written at bin_file, which must be what the URI names).
inline std::string gltf_external(const TriMesh& m, const std::string& bin_uri, const std::filesystem::path& bin_file) {
  std::string bin;
  for (const auto& p : m.positions)
    for (int k = 0; k < 3; ++k) append_raw<float>(bin, p[k]);
  const std::size_t pos_bytes = bin.size();
  for (std::uint32_t i : m.indices) append_raw<std::uint32_t>(bin, i);
  write_bytes(bin_file, bin);
  std::ostringstream os;
  os << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"byteLength": )" << bin.size() << R"(, "uri": ")" << bin_uri << R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": )" << pos_bytes << R"(},
                    {"buffer": 0, "byteOffset": )" << pos_bytes << R"(, "byteLength": )" << bin.size() - pos_bytes << R"(}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": )" << m.positions.size() << R"(, "type": "VEC3"},
                  {"bufferView": 1, "componentType": 5125, "count": )" << m.indices.size() << R"(, "type": "SCALAR"}]})";
  return os.str();
}

}  // namespace lct::test
