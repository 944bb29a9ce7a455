#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <tuple>

#include "core/error.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/mesh_io.hpp"
#include "scenarios/mesh_primitives.hpp"
#include "mesh_files.hpp"
#include "test_util.hpp"

using namespace lct;
namespace fs = std::filesystem;

namespace {

const Vec3 kCenter(10, 20, 30), kSize(40, 60, 80);  // a box in mm, as a scanner writes it

TriMesh known_box() {
  TriMesh m;
  meshgen::add_box(m, kCenter, kSize);
  return m;
}

std::string load_error(const fs::path& p) {
  try {
    load_mesh(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// The loaded mesh is the known box: 12 outward triangles, its bounding box,
/// its 8 corners and nothing else.
void check_box(const TriMesh& m, double unit = 1.0, const Eigen::Affine3d& T = Eigen::Affine3d::Identity()) {
  REQUIRE(m.num_triangles() == 12);
  REQUIRE(m.normals.size() == m.positions.size());
  std::set<std::tuple<long, long, long>> corners;
  for (const auto& p : m.positions) {
    const Eigen::Vector3d q = T.inverse() * p.cast<double>() / unit;  // back in the file's mm
    corners.insert({std::lround(q.x()), std::lround(q.y()), std::lround(q.z())});
    for (int k = 0; k < 3; ++k) CHECK(std::abs(std::abs(q[k] - kCenter[k]) - kSize[k] / 2) < 1e-3);
  }
  CHECK(corners.size() == 8);
  const Eigen::Vector3d c = T * (kCenter * unit);
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const Eigen::Vector3d a = m.positions[m.indices[t]].cast<double>();
    const Eigen::Vector3d n = (m.positions[m.indices[t + 1]].cast<double>() - a).cross(m.positions[m.indices[t + 2]].cast<double>() - a);
    CHECK(n.dot(a - c) > 0);  // counter-clockwise seen from outside
  }
}

}  // namespace

TEST_CASE("OBJ, PLY (ascii, binary) and STL (ascii, binary) files of a box load as that box", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_formats");
  const TriMesh box = known_box();
  // The OBJ names a material library that exists and would colour it red: it is not read.
  test::write_bytes(dir / "box.mtl", "newmtl red\nKd 1 0 0\n");
  test::write_bytes(dir / "box.obj", test::obj_text(box, true, "mtllib box.mtl\nusemtl red\n"));
  test::write_bytes(dir / "box_ascii.ply", test::ply_ascii(box));
  test::write_bytes(dir / "box_binary.ply", test::ply_binary(box));
  test::write_bytes(dir / "box_ascii.stl", test::stl_ascii(box));
  test::write_bytes(dir / "box_binary.stl", test::stl_binary(box));
  for (const char* name : {"box.obj", "box_ascii.ply", "box_binary.ply", "box_ascii.stl", "box_binary.stl"}) {
    INFO(name);
    const TriMesh m = load_mesh(dir / name);
    check_box(m);
    CHECK(m.base_color == TriMesh{}.base_color);
    CHECK(mesh_dependencies(dir / name).empty());
  }
  // Identical vertices are joined: add_box writes 24 (4 per face); OBJ and
  // PLY carry positions only, so they become the 8 corners; STL's 36 facet
  // corners become 24 (position and facet normal equal).
  CHECK(load_mesh(dir / "box.obj").positions.size() == 8);
  CHECK(load_mesh(dir / "box_binary.ply").positions.size() == 8);
  CHECK(load_mesh(dir / "box_ascii.ply").positions.size() == 8);
  CHECK(load_mesh(dir / "box_binary.stl").positions.size() == 24);
  CHECK(load_mesh(dir / "box_ascii.stl").positions.size() == 24);
}

TEST_CASE("identical vertices of a triangle soup are joined", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_join");
  TriMesh soup;
  const TriMesh box = known_box();
  for (std::uint32_t i : box.indices) {  // every triangle its own three vertices
    soup.indices.push_back(static_cast<std::uint32_t>(soup.positions.size()));
    soup.positions.push_back(box.positions[i]);
  }
  test::write_bytes(dir / "soup.ply", test::ply_binary(soup));
  const TriMesh m = load_mesh(dir / "soup.ply");
  check_box(m);
  CHECK(m.positions.size() == 8);  // 36 vertices in the file, 8 distinct
}

TEST_CASE("mesh file extensions are case-insensitive", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_case");
  const TriMesh box = known_box();
  save_mesh_glb(box, dir / "BOX_PISTON.GLB");
  test::write_bytes(dir / "Scan.PLY", test::ply_binary(box));
  test::write_bytes(dir / "part.Stl", test::stl_binary(box));
  test::write_bytes(dir / "part.Obj", test::obj_text(box, false));
  for (const char* name : {"BOX_PISTON.GLB", "Scan.PLY", "part.Stl", "part.Obj"}) {
    INFO(name);
    check_box(load_mesh(dir / name));
  }
  CHECK(mesh_extension("a/B.GlTf") == ".gltf");
  CHECK(contains(load_error(dir / "box.3DS"), "box.3DS: unsupported mesh extension '.3DS' (expected .glb, .gltf, .obj, .ply or .stl)"));
}

TEST_CASE("a glTF with an external .bin loads and names the .bin as its dependency", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_gltf_bin");
  const TriMesh box = known_box();
  test::write_bytes(dir / "box.gltf", test::gltf_external(box, "buffers/box%20data.bin", dir / "buffers" / "box data.bin"));
  const TriMesh m = load_mesh(dir / "box.gltf");
  check_box(m);
  CHECK(m.positions == box.positions);
  CHECK(m.indices == box.indices);
  const std::vector<fs::path> deps = mesh_dependencies(dir / "box.gltf");
  REQUIRE(deps.size() == 1);
  CHECK(deps[0] == fs::path("buffers/box data.bin"));
  // Without the .bin the error names the glTF and the missing file.
  fs::remove(dir / "buffers" / "box data.bin");
  const std::string e = load_error(dir / "box.gltf");
  CHECK(contains(e, "box.gltf: buffers[0].uri 'buffers/box%20data.bin': file not found"));
}

TEST_CASE("a glTF buffer or image outside its folder, absolute or a device is an InputError, nothing read", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_gltf_uri");
  const TriMesh box = known_box();
  const std::string good = test::gltf_external(box, "box.bin", dir / "sub" / "box.bin");
  fs::create_directories(dir / "sub" / "folder");
  fs::create_symlink("/dev/zero", dir / "sub" / "zero.bin");
  fs::create_symlink(dir / "box.bin", dir / "sub" / "outside.bin");
  test::write_bytes(dir / "box.bin", "outside");
  const auto with_uri = [&](const std::string& name, const std::string& uri) {
    std::string text = good;
    text.replace(text.find("\"box.bin\""), 9, "\"" + uri + "\"");
    test::write_bytes(dir / "sub" / name, text);
    return load_error(dir / "sub" / name);
  };
  CHECK(contains(with_uri("dev_zero.gltf", "/dev/zero"), "dev_zero.gltf: buffers[0].uri '/dev/zero': an absolute path"));
  CHECK(contains(with_uri("encoded.gltf", "%2Fdev%2Fzero"), "encoded.gltf: buffers[0].uri '%2Fdev%2Fzero': an absolute path"));
  CHECK(contains(with_uri("passwd.gltf", "../../etc/passwd"), "passwd.gltf: buffers[0].uri '../../etc/passwd': leaves the glTF's folder"));
  CHECK(contains(with_uri("up.gltf", "../box.bin"), "up.gltf: buffers[0].uri '../box.bin': leaves the glTF's folder"));
  CHECK(contains(with_uri("link_dev.gltf", "zero.bin"), "link_dev.gltf: buffers[0].uri 'zero.bin': not a regular file"));
  CHECK(contains(with_uri("link_out.gltf", "outside.bin"), "link_out.gltf: buffers[0].uri 'outside.bin': a symbolic link out of the glTF's folder"));
  CHECK(contains(with_uri("folder.gltf", "folder"), "folder.gltf: buffers[0].uri 'folder': not a regular file"));
  CHECK_THROWS_AS(mesh_dependencies(dir / "sub" / "passwd.gltf"), InputError);
  // An image URI is checked as a buffer's is.
  std::string img = good;
  img.insert(img.rfind('}'), R"(, "images": [{"uri": "/etc/passwd"}])");
  test::write_bytes(dir / "sub" / "image.gltf", img);
  CHECK(contains(load_error(dir / "sub" / "image.gltf"), "image.gltf: images[0].uri '/etc/passwd': an absolute path"));
  // The mesh file itself must be a regular file too.
  CHECK(contains(load_error("/dev/zero.ply"), "/dev/zero.ply"));
  fs::create_symlink("/dev/zero", dir / "zero.stl");
  CHECK(contains(load_error(dir / "zero.stl"), "zero.stl: not a regular file"));
}

namespace {

/// A one-buffer glTF of one triangle primitive (data: URI of `bin`) with the
/// given accessors and buffer views.
std::string gltf_with(const std::string& bin, const std::string& accessors, const std::string& views, bool indices) {
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string padded = bin;
  while (padded.size() % 3) padded.push_back('\0');
  std::string enc;
  for (std::size_t i = 0; i < padded.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(padded[i]) << 16) | (static_cast<unsigned char>(padded[i + 1]) << 8) |
                       static_cast<unsigned char>(padded[i + 2]);
    for (int s = 18; s >= 0; s -= 6) enc += b64[(v >> s) & 63];
  }
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0})" + std::string(indices ? R"(, "indices": 1)" : "") + R"(}]}],
    "buffers": [{"byteLength": )" + std::to_string(padded.size()) + R"(, "uri": "data:application/octet-stream;base64,)" + enc + R"("}],
    "bufferViews": )" + views + R"(, "accessors": )" + accessors + "}";
}

}  // namespace

TEST_CASE("sparse glTF accessors for positions and indices are substituted, out-of-range ones refused", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_sparse");
  // bytes 0..35: 3 base positions (all zero); 36..43: sparse indices 1, 2
  // (uint32); 44..67: their values (1,0,0) and (0,1,0); 68..79: triangle
  // indices 0 0 0 as uint32; 80..81 sparse index for them (uint16 2, pad);
  // 84..87 its value 2 -> indices 0 0 2; and (uint32) 88..: index 1 at slot 1.
  std::string bin;
  for (int i = 0; i < 9; ++i) test::append_raw<float>(bin, 0.0f);
  test::append_raw<std::uint32_t>(bin, 1);
  test::append_raw<std::uint32_t>(bin, 2);
  for (float v : {1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) test::append_raw<float>(bin, v);
  for (int i = 0; i < 3; ++i) test::append_raw<std::uint32_t>(bin, 0);
  test::append_raw<std::uint16_t>(bin, 1);
  test::append_raw<std::uint16_t>(bin, 2);
  test::append_raw<std::uint32_t>(bin, 1);
  test::append_raw<std::uint32_t>(bin, 2);
  const std::string views = R"([{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 8},
      {"buffer": 0, "byteOffset": 44, "byteLength": 24}, {"buffer": 0, "byteOffset": 68, "byteLength": 12},
      {"buffer": 0, "byteOffset": 80, "byteLength": 4}, {"buffer": 0, "byteOffset": 84, "byteLength": 8}])";
  const auto positions = [](const std::string& view, const std::string& sparse_extra) {
    return R"({)" + view + R"("componentType": 5126, "count": 3, "type": "VEC3",
      "sparse": {"count": 2, "indices": {"bufferView": 1, "componentType": 5125)" + sparse_extra + R"(}, "values": {"bufferView": 2}}})";
  };
  const std::string indices = R"({"bufferView": 3, "componentType": 5125, "count": 3, "type": "SCALAR",
      "sparse": {"count": 2, "indices": {"bufferView": 4, "componentType": 5123}, "values": {"bufferView": 5}}})";
  const auto list = [](const std::string& a, const std::string& b = "") {  // a JSON array of one or two items
    std::string s("[");
    s += a;
    if (!b.empty()) s += ", " + b;
    s += "]";
    return s;
  };
  // With a base buffer view, and without one (zeros, then the substitution).
  for (const std::string base : {R"("bufferView": 0, )", ""}) {
    test::write_bytes(dir / "sparse.gltf", gltf_with(bin, list(positions(base, ""), indices), views, true));
    const TriMesh m = load_mesh(dir / "sparse.gltf");
    REQUIRE(m.num_triangles() == 1);
    CHECK(m.positions[0] == Eigen::Vector3f(0, 0, 0));
    CHECK(m.positions[1] == Eigen::Vector3f(1, 0, 0));
    CHECK(m.positions[2] == Eigen::Vector3f(0, 1, 0));
    CHECK(m.indices == std::vector<std::uint32_t>{0, 1, 2});
  }
  // A sparse index past the accessor's count (the values 1, 2 read as one
  // uint32 at byte offset 2 = 0x00020000) and a sparse range past its view.
  test::write_bytes(dir / "bad_index.gltf", gltf_with(bin, list(positions("", R"(, "byteOffset": 2)")), views, false));
  CHECK(contains(load_error(dir / "bad_index.gltf"), "bad_index.gltf: POSITION.sparse.indices: "));
  std::string wide = positions("", "");
  wide.replace(wide.find("\"count\": 2"), 10, "\"count\": 3");
  test::write_bytes(dir / "bad_count.gltf", gltf_with(bin, list(wide), views, false));
  CHECK(contains(load_error(dir / "bad_count.gltf"), "bad_count.gltf: POSITION.sparse.indices: accessor count 3 runs past the end of its buffer view"));
  std::string huge = positions("", "");
  huge.replace(huge.find("\"count\": 3"), 10, "\"count\": 4611686018427387905");
  test::write_bytes(dir / "huge.gltf", gltf_with(bin, list(huge), views, false));
  CHECK(contains(load_error(dir / "huge.gltf"), "huge.gltf: POSITION: accessor count 4611686018427387905 exceeds the mesh limit"));
  std::string target = positions("", "");
  target.replace(target.find("\"count\": 3"), 10, "\"count\": 2");
  test::write_bytes(dir / "out_of_range.gltf", gltf_with(bin, list(target), views, false));
  CHECK(contains(load_error(dir / "out_of_range.gltf"), "out_of_range.gltf: POSITION.sparse.indices: index 2 out of range (2 elements)"));
}

TEST_CASE("broken OBJ, PLY and STL files are InputErrors naming the file", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_bad");
  const TriMesh box = known_box();
  const std::string stl = test::stl_binary(box);
  test::write_bytes(dir / "truncated.stl", stl.substr(0, stl.size() - 30));
  CHECK(contains(load_error(dir / "truncated.stl"), "truncated.stl: not a loadable STL file"));
  TriMesh bad_index = box;
  bad_index.indices[4] = 99;
  test::write_bytes(dir / "bad_index.ply", test::ply_binary(bad_index));
  CHECK(contains(load_error(dir / "bad_index.ply"), "bad_index.ply: "));
  test::write_bytes(dir / "bad_index_ascii.ply", test::ply_ascii(bad_index));
  CHECK(contains(load_error(dir / "bad_index_ascii.ply"), "bad_index_ascii.ply: "));
  TriMesh nan = box;
  nan.positions[3].y() = std::numeric_limits<float>::quiet_NaN();
  test::write_bytes(dir / "nan.ply", test::ply_binary(nan));
  CHECK(contains(load_error(dir / "nan.ply"), "nan.ply: vertex 3 has a non-finite coordinate"));
  TriMesh inf = box;
  inf.positions[0].x() = std::numeric_limits<float>::infinity();
  test::write_bytes(dir / "inf.stl", test::stl_binary(inf));
  CHECK(contains(load_error(dir / "inf.stl"), "inf.stl: "));
  CHECK(contains(load_error(dir / "inf.stl"), "non-finite"));
  test::write_bytes(dir / "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1 2 3\n");
  CHECK(contains(load_error(dir / "points.obj"), "points.obj: "));
  test::write_bytes(dir / "empty.ply", "");
  CHECK(contains(load_error(dir / "empty.ply"), "empty.ply: "));
  test::write_bytes(dir / "junk.obj", std::string("\x01\x02\x03 not an obj"));
  CHECK(contains(load_error(dir / "junk.obj"), "junk.obj: "));
  CHECK(contains(load_error(dir / "missing.ply"), "missing.ply: mesh file does not exist"));
}

TEST_CASE("the OBJ reader: corner forms, negative indices, polygons, normals per corner, skipped statements", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_obj");
  // A unit square as one quad, corners v/vt/vn and negative (relative) indices,
  // between statements a real exporter writes.
  test::write_bytes(dir / "quad.obj",
                    "# exported\r\nmtllib quad.mtl\no Quad\ng side\ns off\nusemtl grey\n"
                    "v 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 2\n"
                    "f -4/1/1 -3/2/1 -2/3/1 -1/4/1\nl 1 2\np 3\n");
  const TriMesh quad = load_mesh(dir / "quad.obj");
  REQUIRE(quad.num_triangles() == 2);
  REQUIRE(quad.positions.size() == 4);  // the fan's shared corners joined
  REQUIRE(quad.normals.size() == 4);
  for (const auto& n : quad.normals) CHECK((n - Eigen::Vector3f(0, 0, 1)).norm() < 1e-6f);  // normalised
  const std::vector<std::uint32_t> fan{0, 1, 2, 0, 2, 3};
  CHECK(quad.indices == fan);
  CHECK(quad.positions[2] == Eigen::Vector3f(1, 1, 0));  // w and the vertex colour ignored

  // A vertex with two normals (a sharp edge) stays two vertices; without a
  // normal on every corner the normals are computed (outward, counter-clockwise).
  test::write_bytes(dir / "edge.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 -1\nvn 0 -1 0\nf 1//1 3//1 2//1\nf 1//2 2//2 4//2\n");
  CHECK(load_mesh(dir / "edge.obj").positions.size() == 6);
  test::write_bytes(dir / "computed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 -1\nf 1//1 3//1 2//1\nf 1 2 4\n");
  const TriMesh computed = load_mesh(dir / "computed.obj");
  REQUIRE(computed.positions.size() == 4);
  REQUIRE(computed.normals.size() == 4);
  int found = 0;
  for (std::size_t i = 0; i < computed.positions.size(); ++i) {
    if (computed.positions[i] != Eigen::Vector3f(0, 1, 0)) continue;
    CHECK((computed.normals[i] - Eigen::Vector3f(0, 0, -1)).norm() < 1e-6f);  // it lies only on that face
    ++found;
  }
  CHECK(found == 1);

  // The box as a scanner exports it: the same box as the other formats.
  test::write_bytes(dir / "box.obj", test::obj_text(known_box(), true, ""));
  check_box(load_mesh(dir / "box.obj"));

  const auto error_of = [&](const char* name, const std::string& text) {
    test::write_bytes(dir / name, text);
    return load_error(dir / name);
  };
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  CHECK(contains(error_of("unknown.obj", tri + "fc 1 2 3\n"), "unknown.obj: not a loadable Wavefront OBJ file: line 4: unknown statement 'fc'"));
  CHECK(contains(error_of("range.obj", tri + "f 1 2 4\n"), "range.obj: not a loadable Wavefront OBJ file: a face uses vertex 4 of 3"));
  CHECK(contains(error_of("zero.obj", tri + "f 0 1 2\n"), "zero.obj: not a loadable Wavefront OBJ file: line 4: '0' is not a vertex index"));
  CHECK(contains(error_of("before.obj", tri + "f -1 -2 -4\n"), "line 4: vertex index -4 reaches before the first vertex"));
  CHECK(contains(error_of("min.obj", tri + "f -9223372036854775808 1 2\n"), "line 4: vertex index -9223372036854775808 reaches before the first vertex"));  // no -k overflow
  CHECK(contains(error_of("float.obj", "v 0 1e39 0\n"), "line 1: '1e39' is not a finite number"));  // beyond a float
  CHECK(contains(error_of("free_form.obj", tri + "trace_obj x\nctech cparm 1\nf 1 2 3\n"), "(no error)"));
  // A normal beyond a float's range or of no direction: normals computed instead.
  test::write_bytes(dir / "huge_normal.obj", tri + "vn 3e38 3e38 0\nf 1//1 2//1 3//1\n");
  const TriMesh huge = load_mesh(dir / "huge_normal.obj");
  REQUIRE(huge.normals.size() == 3);
  for (const auto& n : huge.normals) CHECK((n - Eigen::Vector3f(0.70710677f, 0.70710677f, 0)).norm() < 1e-6f);  // normalised in double
  CHECK(contains(error_of("normal.obj", tri + "vn 0 0 1\nf 1//1 2//1 3//2\n"), "normal.obj: not a loadable Wavefront OBJ file: a face uses normal 2 of 1"));
  CHECK(contains(error_of("nan.obj", "v 0 nan 0\n"), "nan.obj: not a loadable Wavefront OBJ file: line 1: 'nan' is not a finite number (expected the y coordinate)"));
  CHECK(contains(error_of("huge.obj", "v 0 1e999 0\n"), "line 1: '1e999' is not a finite number"));
  CHECK(contains(error_of("short.obj", "v 0 1\n"), "line 1: 'v' takes x y z"));
  CHECK(contains(error_of("line.obj", tri + "f 1 2\n"), "line 4: a face has at least 3 corners, this one 2"));
  CHECK(contains(error_of("slashes.obj", tri + "f 1/1/1/1 2 3\n"), "line 4: '1/1/1/1' has more than v/vt/vn"));
  CHECK(contains(error_of("nofaces.obj", tri + "l 1 2\n"), "nofaces.obj: the Wavefront OBJ file holds no triangle mesh (expected at least one face 'f')"));
  // assimp 5.2's OBJ reader crashed on these 16 bytes (found by fuzz_mesh).
  CHECK(contains(error_of("fuzz_crash.obj", std::string("mtllib b\0map_ns\0", 16)), "fuzz_crash.obj: the Wavefront OBJ file holds no triangle mesh"));
}

namespace {

/// `v` as the bytes of a big-endian `T`.
template <class T>
std::string big_endian(T v) {
  std::string b(sizeof(T), '\0');
  std::memcpy(b.data(), &v, sizeof(T));
  std::reverse(b.begin(), b.end());
  return b;
}

}  // namespace

TEST_CASE("the PLY reader: big endian, normals, quads, other elements and properties read past", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_ply");
  // A unit square as one quad, in big endian, with normals, a colour per
  // vertex, a double, an element before and after and a list it does not use.
  std::string ply =
      "ply\r\nformat binary_big_endian 1.0\r\ncomment from a scanner\r\nobj_info scanner 3\r\nelement camera 1\r\nproperty list ushort double view\r\n"
      "element vertex 4\r\nproperty double x\r\nproperty float y\r\nproperty float z\r\nproperty uchar red\r\nproperty float nx\r\n"
      "property float ny\r\nproperty float nz\r\nelement face 1\r\nproperty uchar flags\r\nproperty list uint8 uint32 vertex_index\r\n"
      "element edge 1\r\nproperty int a\r\nproperty int b\r\nend_header\r\n";
  ply += big_endian<std::uint16_t>(2) + big_endian(1.5) + big_endian(-2.5);
  const float xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const auto& v : xy) ply += big_endian<double>(v[0]) + big_endian(v[1]) + big_endian(0.0f) + '\x7f' + big_endian(0.0f) + big_endian(0.0f) + big_endian(3.0f);
  ply += std::string("\x01\x04", 2);
  for (std::uint32_t i = 0; i < 4; ++i) ply += big_endian(i);
  ply += big_endian<std::int32_t>(0) + big_endian<std::int32_t>(1);
  test::write_bytes(dir / "quad.ply", ply);
  const TriMesh quad = load_mesh(dir / "quad.ply");
  REQUIRE(quad.num_triangles() == 2);
  REQUIRE(quad.positions.size() == 4);
  CHECK(quad.indices == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3});
  CHECK(quad.positions[2] == Eigen::Vector3f(1, 1, 0));
  REQUIRE(quad.normals.size() == 4);
  for (const auto& n : quad.normals) CHECK((n - Eigen::Vector3f(0, 0, 1)).norm() < 1e-6f);  // the file's, normalised

  // The same quad in ascii, numbers over lines as the format allows.
  test::write_bytes(dir / "quad_ascii.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                                            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0\n0 1 1 0 0 1 0\n4 0 1 2 3\n");
  const TriMesh ascii = load_mesh(dir / "quad_ascii.ply");
  CHECK(ascii.indices == quad.indices);
  CHECK(ascii.positions == quad.positions);
  REQUIRE(ascii.normals.size() == 4);  // computed
  CHECK((ascii.normals[0] - Eigen::Vector3f(0, 0, 1)).norm() < 1e-6f);

  const auto error_of = [&](const char* name, const std::string& text) {
    test::write_bytes(dir / name, text);
    return load_error(dir / name);
  };
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string tri = "0 0 0\n1 0 0\n0 1 0\n";
  CHECK(contains(error_of("ok.ply", head + faces + tri + "3 0 1 2\n"), "(no error)"));
  CHECK(contains(error_of("short.ply", head + faces + tri + "3 0 1\n"), "short.ply: not a loadable PLY file: the file ends before face 0's vertex_indices"));
  CHECK(contains(error_of("word.ply", head + faces + "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"), "word.ply: not a loadable PLY file: vertex 1's y is 'x' (expected a number)"));
  CHECK(contains(error_of("fraction.ply", head + faces + tri + "3 0 1.5 2\n"), "face 0's vertex_indices is '1.5' (expected an integer in -2147483648..2147483647)"));
  // An integer beyond its type (fuzz_mesh found 7.8e72 converted to an index).
  CHECK(contains(error_of("huge.ply", head + faces + tri + "3 0 7.8e72 2\n"), "face 0's vertex_indices is '7.8e72' (expected an integer in -2147483648..2147483647)"));
  CHECK(contains(error_of("count.ply", head + faces + tri + "256 0 1 2\n"), "face 0's vertex_indices count is '256' (expected an integer in 0..255)"));
  CHECK(contains(error_of("range.ply", head + faces + tri + "3 0 1 3\n"), "range.ply: face 0 uses vertex 3 of 3"));
  CHECK(contains(error_of("negative.ply", head + faces + tri + "3 0 -1 2\n"), "negative.ply: face 0 uses vertex -1 of 3"));
  CHECK(contains(error_of("noz.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n" + faces + "0 0\n1 0\n0 1\n3 0 1 2\n"),
                 "noz.ply: not a loadable PLY file: the element vertex has no property x, y or z"));
  CHECK(contains(error_of("nolist.ply", head + "element face 1\nproperty int vertex_indices\nend_header\n" + tri + "3\n"),
                 "nolist.ply: not a loadable PLY file: the element face has no list vertex_indices"));
  CHECK(contains(error_of("float_list.ply", head + "element face 1\nproperty list uchar float vertex_indices\nend_header\n" + tri + "3 0 1 2\n"),
                 "face.vertex_indices has items of a floating-point type"));
  CHECK(contains(error_of("list_type.ply", head + "element face 1\nproperty list float int vertex_indices\nend_header\n" + tri + "3 0 1 2\n"),
                 "list_type.ply: not a loadable PLY file: header line 8: expected 'property list COUNT_TYPE ITEM_TYPE NAME'"));
  CHECK(contains(error_of("comment_end.ply", "ply\nformat ascii 1.0\ncomment end_header\n"), "comment_end.ply: not a loadable PLY file: no end_header line"));
  CHECK(contains(error_of("points.ply", head + "end_header\n" + tri), "points.ply: the PLY file holds no triangle mesh"));
  // An element without properties counts instances it never reads: no loop over them.
  std::string empty_elements = "ply\nformat ascii 1.0\n";
  for (int i = 0; i < 2000; ++i) empty_elements += "element e" + std::to_string(i) + " 20000000\n";
  CHECK(contains(error_of("empty_elements.ply", empty_elements + "end_header\n"), "empty_elements.ply: the PLY file holds no triangle mesh"));
  // Binary: a list count that runs past the end of the file (assimp 5.2
  // read past its buffer on bodies like this, found by fuzz_mesh).
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n" + faces;
  for (float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) bin += std::string(reinterpret_cast<const char*>(&c), 4);
  CHECK(contains(error_of("overrun.ply", bin + std::string("\xff\0\0\0\0\1\0\0\0", 9)),
                 "overrun.ply: not a loadable PLY file: the file ends inside face 0's vertex_indices (expected the body the header announces)"));
}

TEST_CASE("the STL reader: binary behind a 'solid' header, ascii polygons and solids, degenerate facets dropped", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_stl");
  const TriMesh box = known_box();
  // Exporters that write "solid" into a binary header: the size decides.
  std::string bin = test::stl_binary(box);
  bin.replace(0, 5, "solid");
  test::write_bytes(dir / "solid_header.stl", bin);
  check_box(load_mesh(dir / "solid_header.stl"));
  // ascii: two solids, a quad loop, the file's normal (wrong here) not used, a degenerate facet dropped.
  test::write_bytes(dir / "two.stl",
                    "solid a\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\n"
                    "endsolid a\nsolid b\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\nendloop\nendfacet\nendsolid\n");
  const TriMesh two = load_mesh(dir / "two.stl");
  REQUIRE(two.num_triangles() == 2);
  CHECK(two.positions.size() == 4);
  for (const auto& n : two.normals) CHECK((n - Eigen::Vector3f(0, 0, 1)).norm() < 1e-6f);

  const auto error_of = [&](const char* name, const std::string& text) {
    test::write_bytes(dir / name, text);
    return load_error(dir / name);
  };
  const std::string facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
  CHECK(contains(error_of("ok.stl", "solid\n" + facet + "endsolid\n"), "(no error)"));
  CHECK(contains(error_of("loop.stl", "solid x\nfacet normal 0 0 1\nouter lop\n"), "loop.stl: not a loadable STL file: line 3: expected 'loop', got 'lop'"));
  CHECK(contains(error_of("number.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 nan 0\n"), "number.stl: not a loadable STL file: line 4: expected a finite number, got 'nan'"));
  CHECK(contains(error_of("two_vertices.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n"), "line 6: expected at least 3 vertices in a loop"));
  // No endsolid, and a normal an exporter wrote as nan: read as assimp read them.
  CHECK(contains(error_of("unended.stl", "solid x\nfacet normal nan -1.#IND 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"), "(no error)"));
  CHECK(contains(error_of("cut.stl", "solid x\n" + facet + "facet normal 0 0 1\nouter loop\nvertex 0 0 0\n"), "cut.stl: not a loadable STL file: line 12: expected 'vertex' or 'endloop', got the end of the file"));
  CHECK(contains(error_of("flat.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\nendloop\nendfacet\nendsolid\n"),
                 "flat.stl: the STL file holds no triangle mesh (expected at least one triangle of non-zero area)"));
  CHECK(contains(error_of("tiny.stl", "abc"), "tiny.stl: not a loadable STL file: 3 bytes, neither ascii ('solid' ...) nor binary (at least 84 bytes)"));
}

namespace {

const char* kMechanism = R"({"format": "lctrack-mechanism/1", "name": "scan", "links": [
  {"name": "base", "mesh": "box.glb", "role": "static_occluder"},
  {"name": "arm", "parent": "base", "mesh": "scan_mm.PLY", "role": "tracked", "mesh_transform": TRANSFORM,
   "joint": {"type": "revolute", "axis": [0, 0, 1], "point_m": [0, 0, 0]}}]})";

std::string mechanism_with(const std::string& transform) {
  std::string s = kMechanism;
  s.replace(s.find("TRANSFORM"), 9, transform);
  return s;
}

}  // namespace

TEST_CASE("a link's mesh_transform scales mm to metres, rotates and translates vertices and normals", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_transform");
  const TriMesh box = known_box();
  TriMesh metres = box;
  for (auto& p : metres.positions) p *= 1e-3f;
  save_mesh_glb(metres, dir / "box.glb");
  test::write_bytes(dir / "scan_mm.PLY", test::ply_binary(box));
  test::write_file(dir / "mechanism.json",
                   mechanism_with(R"({"scale": 0.001, "rotation_rpy_deg": [10, -20, 90], "translation_m": [0.1, 0, -0.05]})"));
  std::vector<std::string> warnings;
  const MechanismModel model = load_mechanism(dir / "mechanism.json", &warnings);
  CHECK(warnings.empty());
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-20 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX())).toRotationMatrix();
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0.1, 0, -0.05);
  REQUIRE(model.link_mesh_transforms.size() == 2);
  CHECK(model.link_mesh_transforms[0].is_identity());
  CHECK(model.link_mesh_transforms[1].matrix().isApprox(T * Eigen::Scaling(1e-3), 1e-12));
  const TriMesh& arm = model.link_meshes[1];
  check_box(arm, 1e-3, T);
  const TriMesh file = load_mesh(dir / "scan_mm.PLY");
  REQUIRE(arm.positions.size() == file.positions.size());
  for (std::size_t i = 0; i < arm.positions.size(); ++i) {
    CHECK((arm.positions[i].cast<double>() - T * (1e-3 * file.positions[i].cast<double>())).norm() < 1e-7);
    CHECK((arm.normals[i].cast<double>() - R * file.normals[i].cast<double>()).norm() < 1e-6);
  }

  // Round trip: save_mechanism writes the transform back, loading it gives the same model.
  save_mechanism(model, dir / "copy" / "mechanism.json");
  const MechanismModel back = load_mechanism(dir / "copy" / "mechanism.json");
  CHECK(back.link_mesh_transforms == model.link_mesh_transforms);
  CHECK(back.link_meshes[1].positions == arm.positions);
  CHECK(back.link_meshes[1].normals == arm.normals);
}

TEST_CASE("a non-uniform mesh_transform scale maps normals by the inverse transpose", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_transform_nonuniform");
  // A tetrahedron (smooth vertex normals, not axis-aligned) scaled [1, 3, 0.5].
  TriMesh tet;
  tet.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tet.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  save_mesh_glb(tet, dir / "box.glb");
  test::write_bytes(dir / "scan_mm.PLY", test::ply_binary(tet));
  test::write_file(dir / "mechanism.json", mechanism_with(R"({"scale": [1, 3, 0.5]})"));
  const MechanismModel model = load_mechanism(dir / "mechanism.json");
  const TriMesh& m = model.link_meshes[1];
  REQUIRE(m.positions.size() == 4);
  const Eigen::Matrix3d S = Eigen::Vector3d(1, 3, 0.5).asDiagonal();
  const TriMesh file = load_mesh(dir / "scan_mm.PLY");
  for (std::uint32_t v = 0; v < 4; ++v) {
    CHECK((m.positions[v].cast<double>() - S * file.positions[v].cast<double>()).norm() < 1e-6);
    const Eigen::Vector3d expected = (S.inverse().transpose() * file.normals[v].cast<double>()).normalized();
    CHECK((m.normals[v].cast<double>() - expected).norm() < 1e-6);
  }
  // The inverse transpose keeps a face's normal perpendicular to its scaled edges.
  TriMesh one_face;
  one_face.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 1}};
  one_face.indices = {0, 1, 2};
  compute_vertex_normals(one_face);
  MeshTransform t;
  t.scale = Eigen::Vector3d(1, 3, 0.5);
  apply_mesh_transform(t, one_face);
  const Eigen::Vector3d n = one_face.normals[0].cast<double>();
  CHECK(std::abs(n.dot((one_face.positions[1] - one_face.positions[0]).cast<double>())) < 1e-6);
  CHECK(std::abs(n.dot((one_face.positions[2] - one_face.positions[0]).cast<double>())) < 1e-6);
  save_mechanism(model, dir / "copy.json");
  CHECK(load_mechanism(dir / "copy.json").link_mesh_transforms == model.link_mesh_transforms);
}

TEST_CASE("a bad mesh_transform is an InputError naming its JSON path", "[scenarios][mesh_io]") {
  const auto dir = test::scratch("mesh_transform_bad");
  const TriMesh box = known_box();
  save_mesh_glb(box, dir / "box.glb");
  test::write_bytes(dir / "scan_mm.PLY", test::ply_binary(box));
  const auto error = [&](const std::string& transform, std::vector<std::string>* warnings = nullptr) {
    test::write_file(dir / "mechanism.json", mechanism_with(transform));
    try {
      load_mechanism(dir / "mechanism.json", warnings);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK(contains(error(R"({"scale": 0})"), "mechanism.json: links[1].mesh_transform.scale: expected positive scale factors"));
  CHECK(contains(error(R"({"scale": [1, -1, 1]})"), "links[1].mesh_transform.scale: expected positive scale factors"));
  CHECK(contains(error(R"({"scale": "mm"})"), "links[1].mesh_transform.scale: expected a number or [sx, sy, sz]"));
  CHECK(contains(error(R"({"scale": [1, 2]})"), "links[1].mesh_transform.scale"));
  CHECK(contains(error(R"({"rotation_rpy_deg": [0, 0]})"), "links[1].mesh_transform.rotation_rpy_deg"));
  CHECK(contains(error(R"({"translation_m": [0, null, 0]})"), "links[1].mesh_transform.translation_m"));
  CHECK(contains(error(R"([0.001])"), "links[1].mesh_transform:"));
  CHECK(contains(error(R"({"scale": 1e38})"), "links[1].mesh_transform: "));
  CHECK(contains(error(R"({"scale": 1e38})"), "non-finite"));
  std::vector<std::string> warnings;
  CHECK(error(R"({"scale": 0.001, "unit": "mm"})", &warnings) == "(no error)");
  REQUIRE(warnings.size() == 1);
  CHECK(contains(warnings[0], "links[1].mesh_transform.unit"));
}
