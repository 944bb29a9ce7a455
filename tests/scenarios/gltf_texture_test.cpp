#include <catch2/catch.hpp>

#include <cstring>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/mesh_defects.hpp"
#include "scenarios/mesh_io.hpp"
#include "scenarios/scan_formats.hpp"
#include "test_util.hpp"

using namespace lct;

namespace {

std::string base64(const std::string& bytes) {
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string enc;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    unsigned v = 0;
    for (std::size_t k = 0; k < 3; ++k) v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    enc += b64[(v >> 18) & 63];
    enc += b64[(v >> 12) & 63];
    enc += n > 1 ? b64[(v >> 6) & 63] : '=';
    enc += n > 2 ? b64[v & 63] : '=';
  }
  return enc;
}

template <typename T>
void append(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

/// A 2x2 BGR texture: red, green on top; blue, white below.
cv::Mat four_colours() {
  cv::Mat img(2, 2, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  img.at<cv::Vec3b>(0, 1) = {0, 255, 0};
  img.at<cv::Vec3b>(1, 0) = {255, 0, 0};
  img.at<cv::Vec3b>(1, 1) = {255, 255, 255};
  return img;
}

std::string png_bytes(const cv::Mat& img) {
  std::vector<unsigned char> png;
  REQUIRE(cv::imencode(".png", img, png));
  return std::string(png.begin(), png.end());
}

/// A hand-written .gltf: a 1 m quad in z = 0 (corners (-0.5, -0.5) ...
/// (0.5, 0.5)), TEXCOORD_0 as normalized unsigned shorts mapping the
/// texture's top row to +y, uint16 indices, a material with the base colour
/// factor (0.5, 1, 1) and a baseColorTexture whose image is `image_json`
/// (the images[0] object). `material_extra` is spliced into the texture
/// reference (e.g. an extension).
std::string quad_gltf(const std::string& image_json, const std::string& texture_info_extra = "") {
  std::string bin;
  const float pos[12] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
  for (float p : pos) append(bin, p);
  const std::uint16_t uv[8] = {0, 65535, 65535, 65535, 65535, 0, 0, 0};
  for (std::uint16_t t : uv) append(bin, t);
  const std::uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
  for (std::uint16_t i : idx) append(bin, i);
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
    "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1.0, 1.0, 1.0],
                                            "baseColorTexture": {"index": 0)" + texture_info_extra + R"(}}}],
    "textures": [{"source": 0}],
    "images": [)" + image_json + R"(],
    "buffers": [{"byteLength": 76, "uri": "data:application/octet-stream;base64,)" + base64(bin) + R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 16},
                    {"buffer": 0, "byteOffset": 64, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, -0.5, 0], "max": [0.5, 0.5, 0]},
                  {"bufferView": 1, "componentType": 5123, "normalized": true, "count": 4, "type": "VEC2"},
                  {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}]})";
}

bool same_image(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

const std::vector<Eigen::Vector2f> kQuadUv{{0, 1}, {1, 1}, {1, 0}, {0, 0}};

}  // namespace

TEST_CASE("glTF base colour texture: texcoords and the image from a file beside the .gltf or a data URI", "[scenarios]") {
  const auto dir = test::scratch("gltf_texture");
  const cv::Mat img = four_colours();
  REQUIRE(cv::imwrite((dir / "tex.png").string(), img));
  test::write_file(dir / "file.gltf", quad_gltf(R"({"uri": "tex.png"})"));
  test::write_file(dir / "data.gltf", quad_gltf(R"({"uri": "data:image/png;base64,)" + base64(png_bytes(img)) + R"("})"));
  for (const char* name : {"file.gltf", "data.gltf"}) {
    INFO(name);
    cv::Mat texture;
    const TriMesh m = load_mesh(dir / name, &texture);
    REQUIRE(m.num_triangles() == 2);
    CHECK(m.texcoords == kQuadUv);  // normalized unsigned shorts 0 and 65535: exactly 0 and 1
    CHECK(same_image(texture, img));
    CHECK(m.base_color == Eigen::Vector3f(0.5f, 1.0f, 1.0f));  // the factor the texture is multiplied by
  }
  CHECK(mesh_dependencies(dir / "file.gltf") == std::vector<std::filesystem::path>{"tex.png"});
  // A JPEG loads too (lossy: compared loosely).
  cv::Mat big;
  cv::resize(img, big, cv::Size(32, 32), 0, 0, cv::INTER_NEAREST);
  REQUIRE(cv::imwrite((dir / "tex.jpg").string(), big));
  test::write_file(dir / "jpeg.gltf", quad_gltf(R"({"uri": "tex.jpg"})"));
  cv::Mat jpeg;
  load_mesh(dir / "jpeg.gltf", &jpeg);
  REQUIRE(jpeg.size() == big.size());
  REQUIRE(jpeg.type() == CV_8UC3);
  CHECK(cv::norm(jpeg(cv::Rect(4, 4, 8, 8)), big(cv::Rect(4, 4, 8, 8)), cv::NORM_INF) < 40);
  // Without an out-parameter the image is still checked, and untextured
  // files give an empty texture.
  CHECK(load_mesh(dir / "file.gltf").texcoords == kQuadUv);
  TriMesh plain;
  plain.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  plain.indices = {0, 1, 2};
  save_mesh_glb(plain, dir / "plain.glb");
  cv::Mat none = img.clone();
  CHECK(load_mesh(dir / "plain.glb", &none).texcoords.empty());
  CHECK(none.empty());
}

TEST_CASE("glTF texture round trip through save_mesh_glb, a mechanism and mesh defects", "[scenarios]") {
  const auto dir = test::scratch("gltf_texture_glb");
  TriMesh m;
  m.positions = {{-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.texcoords = kQuadUv;
  m.base_color = {1.0f, 0.25f, 0.5f};
  compute_vertex_normals(m);
  const cv::Mat img = four_colours();
  save_mesh_glb(m, dir / "quad.glb", img);
  cv::Mat texture;
  const TriMesh r = load_mesh(dir / "quad.glb", &texture);
  CHECK(r.positions == m.positions);
  CHECK(r.texcoords == m.texcoords);
  CHECK(r.base_color == m.base_color);
  CHECK(same_image(texture, img));
  CHECK(mesh_dependencies(dir / "quad.glb").empty());  // the image is in the .glb
  CHECK_THROWS_AS(save_mesh_glb(m, dir / "no_image.glb"), InputError);  // texcoords without their image

  // A mechanism keeps each link's texture; mesh defects keep texcoords
  // (interpolated where triangles are split) and write the texture back.
  test::write_file(dir / "mech.json", R"({"format": "lctrack-mechanism/1", "name": "plate",
    "links": [{"name": "plate", "mesh": "quad.glb", "role": "tracked"}]})");
  const MechanismModel model = load_mechanism(dir / "mech.json");
  REQUIRE(model.link_textures.size() == 1);
  CHECK(same_image(model.link_textures[0], img));
  MeshDefectOptions options;
  options.holes = 2;
  options.hole_radius_m = 0.1;
  options.noise_sigma_m = 0.0;
  const TriMesh holed = apply_mesh_defects(model.link_meshes[0], options, 1);
  REQUIRE(holed.texcoords.size() == holed.positions.size());
  for (std::size_t i = 0; i < holed.positions.size(); ++i) {
    // On this quad u = x + 0.5 and v = 0.5 - y (before the noise, which is 0 here).
    CHECK(holed.texcoords[i].x() == Approx(holed.positions[i].x() + 0.5f).margin(1e-6));
    CHECK(holed.texcoords[i].y() == Approx(0.5f - holed.positions[i].y()).margin(1e-6));
  }
  write_mesh_defects_variant(model, dir / "holed.json", options);
  const MechanismModel variant = load_mechanism(dir / "holed.json");
  CHECK(same_image(variant.link_textures[0], img));
  CHECK(variant.link_meshes[0].texcoords.size() == variant.link_meshes[0].positions.size());
}

TEST_CASE("joining identical vertices keeps a texture seam", "[scenarios]") {
  // Two triangles sharing an edge whose vertices have the same position and
  // normal but other texture coordinates on each side (a seam): 6 vertices
  // join to 4 without texcoords, stay 6 with them.
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.normals.assign(6, Eigen::Vector3f::UnitZ());
  m.indices = {0, 1, 2, 3, 4, 5};
  TriMesh untextured = m;
  join_identical_vertices(untextured);
  CHECK(untextured.positions.size() == 4);
  m.texcoords = {{0, 0}, {0.5f, 0}, {0, 0.5f}, {0.6f, 0}, {1, 1}, {0, 0.6f}};
  TriMesh seam = m;
  join_identical_vertices(seam);
  CHECK(seam.positions.size() == 6);
  CHECK(seam.texcoords == m.texcoords);
  // Same texcoords on both sides: joined, and each kept vertex keeps its own.
  m.texcoords = {{0, 0}, {0.5f, 0}, {0, 0.5f}, {0.5f, 0}, {1, 1}, {0, 0.5f}};
  join_identical_vertices(m);
  REQUIRE(m.positions.size() == 4);
  REQUIRE(m.texcoords.size() == 4);
  for (std::size_t t = 0; t < m.indices.size(); ++t) {
    const std::uint32_t v = m.indices[t];
    if (m.positions[v] == Eigen::Vector3f(1, 1, 0)) CHECK(m.texcoords[v] == Eigen::Vector2f(1, 1));
    if (m.positions[v] == Eigen::Vector3f(1, 0, 0)) CHECK(m.texcoords[v] == Eigen::Vector2f(0.5f, 0));
  }
}

TEST_CASE("a glTF texture image that is not a readable PNG or JPEG is an InputError naming the files", "[scenarios]") {
  const auto dir = test::scratch("gltf_texture_bad");
  const std::string good = png_bytes(four_colours());
  std::string huge = good;  // IHDR width 30000 (the CRC is never looked at)
  huge[16] = 0;
  huge[17] = 0;
  huge[18] = 0x75;
  huge[19] = 0x30;
  std::vector<unsigned char> jpeg_bytes;
  cv::Mat big;
  cv::resize(four_colours(), big, cv::Size(64, 64), 0, 0, cv::INTER_NEAREST);
  REQUIRE(cv::imencode(".jpg", big, jpeg_bytes));
  const std::string jpeg(jpeg_bytes.begin(), jpeg_bytes.end());
  struct Case {
    const char* file;
    std::string bytes;
    const char* words;
  };
  const std::vector<Case> cases = {
      {"gif.png", std::string("GIF89a\x02\x00\x02\x00", 10), "not a PNG or JPEG image (10 bytes)"},
      {"truncated.png", good.substr(0, 40), "truncated or corrupt image data"},
      {"header.png", good.substr(0, 20), "truncated PNG header"},
      {"huge.png", huge, "its header claims 30000x2 pixels (1..4096 per side at most)"},
      {"jpeg.jpg", std::string("\xFF\xD8\xFF\xD9", 4), "truncated JPEG header"},
      {"cut.jpg", jpeg.substr(0, jpeg.size() / 2), "truncated JPEG image (no end-of-image marker)"},
  };
  for (const Case& c : cases) {
    INFO(c.file);
    test::write_file(dir / c.file, c.bytes);
    const std::string gltf = std::string(c.file) + ".gltf";
    test::write_file(dir / gltf, quad_gltf(std::string(R"({"uri": ")") + c.file + "\"}"));
    const std::string where = (dir / gltf).string() + ": images[0] (" + (dir / c.file).string() + "): unreadable texture image: ";
    CHECK_THROWS_WITH(load_mesh(dir / gltf), Catch::Contains(where) && Catch::Contains(c.words) &&
                                                 Catch::Contains("expected a PNG or JPEG base colour texture"));
  }
  // A missing image: tinygltf cannot read it (the dependency check names it).
  test::write_file(dir / "missing.gltf", quad_gltf(R"({"uri": "missing.png"})"));
  CHECK_THROWS_WITH(load_mesh(dir / "missing.gltf"), Catch::Contains("missing.png"));
}

TEST_CASE("glTF textures lctrack cannot draw right are refused, naming what was expected", "[scenarios]") {
  const auto dir = test::scratch("gltf_texture_refused");
  const cv::Mat img = four_colours();
  REQUIRE(cv::imwrite((dir / "tex.png").string(), img));
  test::write_file(dir / "transform.gltf",
                   quad_gltf(R"({"uri": "tex.png"})", R"(, "extensions": {"KHR_texture_transform": {"scale": [2, 2]}})"));
  CHECK_THROWS_WITH(load_mesh(dir / "transform.gltf"),
                    Catch::Contains("transform.gltf: materials[0].pbrMetallicRoughness.baseColorTexture: extension "
                                    "KHR_texture_transform is not supported"));
  test::write_file(dir / "texcoord1.gltf", quad_gltf(R"({"uri": "tex.png"})", R"(, "texCoord": 1)"));
  CHECK_THROWS_WITH(load_mesh(dir / "texcoord1.gltf"),
                    Catch::Contains("texcoord1.gltf: meshes[0].primitives[0]: no TEXCOORD_1 attribute"));

  // Two primitives with different images, and a textured and an untextured one.
  nlohmann::json two = nlohmann::json::parse(quad_gltf(R"({"uri": "tex.png"})"));
  two["images"].push_back({{"uri", "tex.png"}});
  two["textures"].push_back({{"source", 1}});
  two["materials"].push_back({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}}});
  nlohmann::json second = two["meshes"][0]["primitives"][0];
  second["material"] = 1;
  two["meshes"][0]["primitives"].push_back(second);
  test::write_file(dir / "images.gltf", two.dump());
  CHECK_THROWS_WITH(load_mesh(dir / "images.gltf"),
                    Catch::Contains("images.gltf: meshes[0].primitives[1] uses images[1] as its base colour texture and "
                                    "meshes[0].primitives[0] uses images[0] (expected one texture image per mesh file"));
  two["materials"][1] = {{"pbrMetallicRoughness", nlohmann::json::object()}};
  test::write_file(dir / "mixed.gltf", two.dump());
  CHECK_THROWS_WITH(load_mesh(dir / "mixed.gltf"),
                    Catch::Contains("mixed.gltf: meshes[0].primitives[1] has no base colour texture and meshes[0].primitives[0] "
                                    "has one (expected all triangle primitives of a mesh file textured, or none)"));
}
