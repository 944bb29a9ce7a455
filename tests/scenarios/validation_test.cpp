#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "scenarios/gltf_io.hpp"
#include "scenarios/scenario.hpp"
#include "test_util.hpp"

using namespace lct;
using nlohmann::json;

namespace {

/// A small valid scenario: base (hidden) → arm → tip, a constraint of the tip
/// on a base line, meshes written beside it.
json valid_scenario() {
  return json::parse(R"({
    "format": "lctrack-scenario/1",
    "name": "tiny",
    "mechanism": {
      "name": "tiny",
      "links": [
        {"name": "base", "role": "hidden"},
        {"name": "arm", "parent": "base", "mesh": "tri.glb",
         "joint": {"type": "revolute", "axis": [0, 0, 1], "point_m": [0, 0, 0]}},
        {"name": "tip", "parent": "arm", "mesh": "tri.glb",
         "joint": {"type": "prismatic", "axis": [1, 0, 0]}}
      ],
      "constraints": [
        {"name": "tip_on_x", "type": "point_on_line", "link": "tip", "point_m": [0.1, 0, 0],
         "line": {"link": "base", "point_m": [0, 0, 0], "direction": [1, 0, 0]}}
      ],
      "assembly": {"driving_joints": ["tip"]}
    },
    "motion": {"frames": 2, "driving": [{"joint": "tip", "law": "constant_speed", "speed_mm_per_frame": 1}]},
    "cameras": [{"image_size": [64, 48], "fx": 50, "fy": 50, "cx": 32, "cy": 24,
                 "T_cam_world": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1]}]
  })");
}

std::filesystem::path setup(const std::string& name) {
  const auto dir = test::scratch("validation_" + name);
  TriMesh m;
  m.positions = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}};
  m.indices = {0, 1, 2};
  save_mesh_glb(m, dir / "tri.glb");
  return dir;
}

/// The InputError message of loading `text` as <dir>/scenario.json.
std::string load_error_text(const std::string& name, const std::string& text) {
  const auto dir = setup(name);
  test::write_file(dir / "scenario.json", text);
  try {
    load_scenario(dir / "scenario.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

std::string load_error(const std::string& name, const json& j) { return load_error_text(name, j.dump(2)); }

bool contains(const std::string& what, const std::string& part) {
  if (what.find(part) != std::string::npos) return true;
  UNSCOPED_INFO("message: " << what << "\nexpected to contain: " << part);
  return false;
}

}  // namespace

TEST_CASE("the validation fixture itself loads", "[scenarios]") {
  const auto dir = setup("fixture");
  test::write_file(dir / "scenario.json", valid_scenario().dump(2));
  const Scenario s = load_scenario(dir / "scenario.json");
  CHECK(s.mechanism.num_links() == 3);
  CHECK(s.warnings.empty());
  CHECK(s.motion.driving_values(1)[0] == Approx(0.001));
}

TEST_CASE("malformed JSON names file, line and column", "[scenarios]") {
  const std::string what = load_error_text("malformed", "{\n  \"format\": \"lctrack-scenario/1\",\n  \"name\": ,\n}");
  CHECK(contains(what, "scenario.json:3:11: malformed JSON"));
}

TEST_CASE("a missing required field names its path and what was expected", "[scenarios]") {
  json j = valid_scenario();
  j.erase("cameras");
  CHECK(contains(load_error("missing_cameras", j), "scenario.json: cameras: missing required field (expected an array of cameras"));
  j = valid_scenario();
  j["mechanism"]["links"][1]["joint"].erase("point_m");
  CHECK(contains(load_error("missing_point", j), "scenario.json: mechanism.links[1].joint.point_m: missing required field (expected a point on the axis"));
  j = valid_scenario();
  j["mechanism"]["links"][2].erase("parent");
  CHECK(contains(load_error("missing_parent", j), "mechanism.links[2].parent: missing required field (expected the name of the parent link"));
}

TEST_CASE("a reference to an unknown link names the known ones", "[scenarios]") {
  json j = valid_scenario();
  j["mechanism"]["links"][2]["parent"] = "nope";
  CHECK(contains(load_error("unknown_parent", j), "scenario.json: mechanism.links[2].parent: unknown link 'nope' (expected one of: base, arm, tip)"));
}

TEST_CASE("a cycle of parents is reported with the loop", "[scenarios]") {
  json j = valid_scenario();
  j["mechanism"]["links"][1]["parent"] = "tip";
  CHECK(contains(load_error("cycle", j), "mechanism.links[1].parent: the parents form a cycle (arm -> tip -> arm)"));
  // A parent listed after its child is an order error, not a cycle.
  j = valid_scenario();
  std::swap(j["mechanism"]["links"][1], j["mechanism"]["links"][2]);
  CHECK(contains(load_error("order", j), "mechanism.links[1].parent: parent 'arm' is listed after 'tip' (expected parents before their children)"));
}

TEST_CASE("a mesh that does not load or has no triangles is reported at its link", "[scenarios]") {
  json j = valid_scenario();
  j["mechanism"]["links"][1]["mesh"] = "missing.glb";
  CHECK(contains(load_error("mesh_missing", j), "scenario.json: mechanism.links[1].mesh: expected a mesh file with triangles:"));
  CHECK(contains(load_error("mesh_missing", j), "missing.glb: mesh file does not exist"));
  const auto dir = setup("mesh_empty");
  test::write_file(dir / "empty.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{}]})");
  j["mechanism"]["links"][1]["mesh"] = "empty.gltf";
  test::write_file(dir / "scenario.json", j.dump());
  try {
    load_scenario(dir / "scenario.json");
    FAIL("expected an InputError");
  } catch (const std::invalid_argument& e) {
    CHECK(contains(e.what(), "mechanism.links[1].mesh: expected a mesh file with triangles"));
    CHECK(contains(e.what(), "the mesh has no triangles"));
  }
  j = valid_scenario();
  j["mechanism"]["links"][1].erase("mesh");
  CHECK(contains(load_error("mesh_absent", j), "mechanism.links[1].mesh: missing required field (expected a .glb, .gltf, .obj, .ply or .stl file; only \"hidden\" links may have none)"));
}

TEST_CASE("zero and non-finite directions are rejected with their path", "[scenarios]") {
  json j = valid_scenario();
  j["mechanism"]["links"][1]["joint"]["axis"] = {0, 0, 0};
  CHECK(contains(load_error("zero_axis", j), "scenario.json: mechanism.links[1].joint.axis: expected a non-zero direction"));
  j = valid_scenario();
  j["mechanism"]["constraints"][0]["line"]["direction"] = {0, 0, 0};
  CHECK(contains(load_error("zero_line", j), "mechanism.constraints[0].line.direction: expected a non-zero direction"));
  // JSON has no NaN or infinity; a literal that overflows a double is one.
  std::string text = valid_scenario().dump();
  const std::string axis = "\"axis\":[1,0,0]";
  REQUIRE(text.find(axis) != std::string::npos);
  text.replace(text.find(axis), axis.size(), "\"axis\":[1e999,0,0]");
  CHECK(contains(load_error_text("inf_axis", text), "scenario.json: malformed JSON: [json.exception.out_of_range.406] number overflow parsing '1e999'"));
}

TEST_CASE("a constraint on a link that does not exist is rejected", "[scenarios]") {
  json j = valid_scenario();
  j["mechanism"]["constraints"][0]["link"] = "ghost";
  CHECK(contains(load_error("constraint_link", j), "scenario.json: mechanism.constraints[0].link: unknown link 'ghost' (expected one of: base, arm, tip)"));
  j = valid_scenario();
  j["mechanism"]["constraints"][0]["line"]["link"] = "ghost";
  CHECK(contains(load_error("constraint_line_link", j), "mechanism.constraints[0].line.link: unknown link 'ghost'"));
}

TEST_CASE("other bad values name their path", "[scenarios]") {
  json j = valid_scenario();
  j["mechanism"]["links"][1]["role"] = "visible";
  CHECK(contains(load_error("role", j), "mechanism.links[1].role: expected \"tracked\", \"static_occluder\" or \"hidden\""));
  j = valid_scenario();
  j["cameras"][0]["fx"] = -5;
  CHECK(contains(load_error("fx", j), "cameras[0].fx: expected a focal length > 0 pixels"));
  j = valid_scenario();
  j["cameras"][0]["distortion"] = {0.1, 0.2, 0.3};
  CHECK(contains(load_error("distortion", j), "cameras[0].distortion: expected 0, 4, 5, 8, 12 or 14 OpenCV coefficients, got 3"));
  j = valid_scenario();
  j["motion"]["driving"][0] = {{"joint", "arm"}, {"law", "constant_speed"}, {"speed_deg_per_frame", 1}};
  CHECK(contains(load_error("driving", j), "motion.driving[0].joint: joint 'arm' is not a driving joint"));
  j = valid_scenario();
  j["format"] = "lctrack-scenario/9";
  CHECK(contains(load_error("format", j), "scenario.json: format: expected \"lctrack-scenario/1\""));
}

TEST_CASE("unknown keys are warnings naming their path", "[scenarios]") {
  json j = valid_scenario();
  j["mechanism"]["links"][1]["joint"]["axsi"] = {0, 0, 1};
  j["scene"] = {{"backgrund", "plain"}};
  const auto dir = setup("unknown_keys");
  test::write_file(dir / "scenario.json", j.dump());
  const Scenario s = load_scenario(dir / "scenario.json");
  REQUIRE(s.warnings.size() == 2);
  CHECK(contains(s.warnings[0], "scenario.json: mechanism.links[1].joint.axsi: unknown key"));
  CHECK(contains(s.warnings[1], "scenario.json: scene.backgrund: unknown key"));
}

TEST_CASE("errors in a referenced mechanism file name that file", "[scenarios]") {
  json j = valid_scenario();
  json mech = j["mechanism"];
  mech["links"][2]["joint"]["axis"] = {0, 0, 0};
  const auto dir = setup("mechanism_file");
  test::write_file(dir / "mechanism.json", mech.dump(2));
  j["mechanism"] = "mechanism.json";
  test::write_file(dir / "scenario.json", j.dump(2));
  try {
    load_scenario(dir / "scenario.json");
    FAIL("expected an InputError");
  } catch (const std::invalid_argument& e) {
    CHECK(contains(e.what(), "mechanism.json: links[2].joint.axis: expected a non-zero direction"));
  }
  j["mechanism"] = "nowhere.json";
  test::write_file(dir / "scenario.json", j.dump(2));
  CHECK_THROWS_WITH(load_scenario(dir / "scenario.json"), Catch::Contains("scenario.json: mechanism: mechanism file") &&
                                                              Catch::Contains("does not exist"));
}

TEST_CASE("a camera's depth object: off without it, on with it, every field read and written back", "[scenarios]") {
  const auto dir = setup("depth");
  const auto load = [&](const json& j) {
    test::write_file(dir / "scenario.json", j.dump(2));
    return load_scenario(dir / "scenario.json");
  };
  json j = valid_scenario();
  const Scenario none = load(j);
  CHECK_FALSE(none.cameras[0].depth.enabled);

  // An empty object enables depth with every default.
  j["cameras"][0]["depth"] = json::object();
  const Scenario defaults = load(j);
  CHECK(defaults.warnings.empty());
  const DepthSpec& d = defaults.cameras[0].depth;
  CHECK(d.enabled);
  CHECK(d.scale_mm == 0.1);
  CHECK(d.noise.enabled);
  CHECK(d.noise.sigma_mm == 1.5);
  CHECK(d.noise.reference_z_m == 0.5);
  CHECK(d.noise.edge_px == 1);
  CHECK(d.noise.edge_jump_mm == 10.0);
  CHECK(d.noise.grazing_deg == 75.0);
  CHECK(d.noise.dropout == 0.0);

  j["cameras"][0]["depth"] = json::parse(R"({"enabled": true, "scale_mm": 0.25,
      "noise": {"enabled": false, "sigma_mm": 2.5, "reference_z_m": 1.2, "edge_px": 3, "edge_jump_mm": 4.5,
                "grazing_deg": 80, "dropout": 0.02}})");
  const Scenario given = load(j);
  CHECK(given.warnings.empty());
  const DepthSpec& g = given.cameras[0].depth;
  CHECK(g.enabled);
  CHECK(g.scale_mm == 0.25);
  CHECK_FALSE(g.noise.enabled);
  CHECK(g.noise.sigma_mm == 2.5);
  CHECK(g.noise.reference_z_m == 1.2);
  CHECK(g.noise.edge_px == 3);
  CHECK(g.noise.edge_jump_mm == 4.5);
  CHECK(g.noise.grazing_deg == 80.0);
  CHECK(g.noise.dropout == 0.02);

  // The writer keeps every field, a disabled depth object's included.
  for (const bool enabled : {true, false}) {
    Scenario a = given;
    a.cameras[0].depth.enabled = enabled;
    save_scenario(a, dir / "saved.json");
    const Scenario b = load_scenario(dir / "saved.json");
    CHECK(b.warnings.empty());
    const DepthSpec& x = a.cameras[0].depth;
    const DepthSpec& y = b.cameras[0].depth;
    CHECK(y.enabled == enabled);
    CHECK(y.scale_mm == x.scale_mm);
    CHECK(y.noise.enabled == x.noise.enabled);
    CHECK(y.noise.sigma_mm == x.noise.sigma_mm);
    CHECK(y.noise.reference_z_m == x.noise.reference_z_m);
    CHECK(y.noise.edge_px == x.noise.edge_px);
    CHECK(y.noise.edge_jump_mm == x.noise.edge_jump_mm);
    CHECK(y.noise.grazing_deg == x.noise.grazing_deg);
    CHECK(y.noise.dropout == x.noise.dropout);
  }

  j["cameras"][0]["depth"] = {{"sacle_mm", 1}, {"noise", {{"sigma", 1}}}};
  const Scenario typos = load(j);
  REQUIRE(typos.warnings.size() == 2);
  CHECK(contains(typos.warnings[0], "cameras[0].depth.sacle_mm: unknown key"));
  CHECK(contains(typos.warnings[1], "cameras[0].depth.noise.sigma: unknown key"));
}

TEST_CASE("bad depth values name their JSON path and the range", "[scenarios]") {
  const auto error = [](const std::string& name, const json& depth) {
    json j = valid_scenario();
    j["cameras"][0]["depth"] = depth;
    return load_error("depth_" + name, j);
  };
  const auto noise = [&](const std::string& key, const json& value) { return error("noise_" + key, {{"noise", {{key, value}}}}); };
  CHECK(contains(error("scale_0", {{"scale_mm", 0}}), "scenario.json: cameras[0].depth.scale_mm: expected millimetres per unit in (0, 100], got 0"));
  CHECK(contains(error("scale_101", {{"scale_mm", 101}}), "cameras[0].depth.scale_mm: expected millimetres per unit in (0, 100], got 101"));
  CHECK(contains(error("scale_text", {{"scale_mm", "0.1"}}), "cameras[0].depth.scale_mm: expected a number, got string"));
  CHECK(contains(error("enabled_text", {{"enabled", "yes"}}), "cameras[0].depth.enabled: expected true or false"));
  CHECK(contains(error("not_object", true), "cameras[0].depth: expected an object, got boolean"));
  CHECK(contains(error("noise_not_object", {{"noise", 1.5}}), "cameras[0].depth.noise: expected an object, got number"));
  CHECK(contains(noise("sigma_mm", -1), "cameras[0].depth.noise.sigma_mm: expected a sigma in mm >= 0, got -1"));
  CHECK(contains(noise("reference_z_m", 0), "cameras[0].depth.noise.reference_z_m: expected a depth in m > 0, got 0"));
  CHECK(contains(noise("edge_px", -1), "cameras[0].depth.noise.edge_px: expected a width in 0..4096 pixels, got -1"));
  CHECK(contains(noise("edge_px", 4097), "cameras[0].depth.noise.edge_px: expected a width in 0..4096 pixels, got 4097"));
  CHECK(contains(noise("edge_px", 1.5), "cameras[0].depth.noise.edge_px: expected an integer"));
  CHECK(contains(noise("edge_jump_mm", 0), "cameras[0].depth.noise.edge_jump_mm: expected a depth step in mm > 0, got 0"));
  CHECK(contains(noise("grazing_deg", 0), "cameras[0].depth.noise.grazing_deg: expected an angle in degrees in (0, 90], got 0"));
  CHECK(contains(noise("grazing_deg", 90.5), "cameras[0].depth.noise.grazing_deg: expected an angle in degrees in (0, 90], got 90.5"));
  CHECK(contains(noise("dropout", 1.5), "cameras[0].depth.noise.dropout: expected a fraction in [0, 1], got 1.5"));
  CHECK(contains(noise("dropout", -0.1), "cameras[0].depth.noise.dropout: expected a fraction in [0, 1], got -0.1"));
  // The limits are accepted.
  CHECK(contains(error("scale_100", {{"scale_mm", 100}, {"noise", {{"grazing_deg", 90}, {"dropout", 1}, {"edge_px", 4096}, {"sigma_mm", 0}}}}),
                 "(no error)"));
}
