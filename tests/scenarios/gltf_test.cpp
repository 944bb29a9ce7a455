#include <catch2/catch.hpp>

#include "scenarios/gltf_io.hpp"
#include "scenarios/mesh_io.hpp"
#include "test_util.hpp"

using namespace lct;

TEST_CASE("glTF round trip keeps positions, normals, indices and colour", "[scenarios]") {
  TriMesh m;
  m.positions = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}};
  m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  compute_vertex_normals(m);
  m.base_color = {0.2f, 0.4f, 0.6f};
  const auto dir = test::scratch("gltf");
  save_mesh_glb(m, dir / "tet.glb");
  const TriMesh r = load_mesh(dir / "tet.glb");
  CHECK(r.positions == m.positions);
  CHECK(r.normals == m.normals);
  CHECK(r.indices == m.indices);
  CHECK(r.base_color == m.base_color);
  // Outward normals for this counter-clockwise tetrahedron: vertex 3 points up.
  CHECK(r.normals[3].z() > 0.5f);
  // No temporary file left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);
}

TEST_CASE("glTF node transforms are applied and missing normals computed", "[scenarios]") {
  // A hand-written .gltf: one triangle (embedded base64 buffer, positions
  // only, no indices) under a node translated by (1, 2, 3) and scaled by 2,
  // inside a parent node rotated 90° about z.
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::string bytes(reinterpret_cast<const char*>(pos), sizeof(pos));
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string enc;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    enc += b64[(v >> 18) & 63];
    enc += b64[(v >> 12) & 63];
    enc += b64[(v >> 6) & 63];
    enc += b64[v & 63];
  }
  const std::string gltf = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
    "nodes": [{"rotation": [0, 0, 0.7071067811865476, 0.7071067811865476], "children": [1]},
              {"translation": [1, 2, 3], "scale": [2, 2, 2], "mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
    "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.2, 0.3, 1.0]}}],
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" + enc + R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]}]})";
  const auto dir = test::scratch("gltf_nodes");
  test::write_file(dir / "tri.gltf", gltf);
  const TriMesh m = load_mesh(dir / "tri.gltf");
  REQUIRE(m.num_triangles() == 1);
  // p' = Rz(90°) (2 p + (1, 2, 3)): (0,0,0) -> (-2, 1, 3); (1,0,0) -> (-2, 3, 3); (0,1,0) -> (-4, 1, 3).
  CHECK(m.positions[0].isApprox(Eigen::Vector3f(-2, 1, 3), 1e-6f));
  CHECK(m.positions[1].isApprox(Eigen::Vector3f(-2, 3, 3), 1e-6f));
  CHECK(m.positions[2].isApprox(Eigen::Vector3f(-4, 1, 3), 1e-6f));
  REQUIRE(m.normals.size() == 3);
  for (const auto& n : m.normals) CHECK(n.isApprox(Eigen::Vector3f(0, 0, 1), 1e-6f));
  CHECK(m.base_color.isApprox(Eigen::Vector3f(0.1f, 0.2f, 0.3f)));
}

TEST_CASE("a mesh that does not load or has no triangles is an InputError naming the file", "[scenarios]") {
  const auto dir = test::scratch("gltf_bad");
  test::write_file(dir / "junk.glb", "not a gltf file");
  const auto message = [](const std::filesystem::path& p) {
    try {
      load_mesh(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(message(dir / "junk.glb").find("junk.glb: not a loadable glTF 2.0 file") != std::string::npos);
  CHECK(message(dir / "missing.glb").find("missing.glb: mesh file does not exist") != std::string::npos);
  CHECK(message(dir / "mesh.obj").find("mesh.obj") != std::string::npos);
  test::write_file(dir / "empty.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{}]})");
  CHECK(message(dir / "empty.gltf").find("empty.gltf: the mesh has no triangles") != std::string::npos);
}
