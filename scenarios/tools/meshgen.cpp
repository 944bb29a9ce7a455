/// lctrack-meshgen DIMS.json: regenerates a mechanism's meshes (.glb) — and,
/// for the parametric kinds, its mechanism.json — from a dimension file, into
/// the dimension file's folder. Kinds:
///   "inline_engine": cylinders on one crankshaft (piston, crank3);
///   "lazy_tongs":    the wardrobe-lift pantograph with a number of stages;
///   "parts":         meshes listed as primitives (any mechanism whose
///                    mechanism.json is written by hand, e.g. fourbar).
/// Dimensions are in millimetres in the files, metres in the outputs.
#include <cmath>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"
#include "scenarios/mesh_primitives.hpp"

namespace {

using lct::TriMesh;
using lct::Vec3;
using nlohmann::json;
using ojson = nlohmann::ordered_json;
namespace jr = lct::json_read;
namespace mg = lct::meshgen;
constexpr double kMm = 1e-3;

struct Gen {
  jr::Context ctx;
  std::filesystem::path dir;
  std::vector<std::string> written;

  double mm(const json& j, const std::string& path, const std::string& key) const {
    const double v = jr::number(ctx, jr::require(ctx, j, path, key, "a length in millimetres"), jr::join(path, key));
    if (!(v > 0)) jr::fail(ctx, jr::join(path, key), "expected a length > 0 mm");
    return v * kMm;
  }
  Eigen::Vector3f color(const json& j, const std::string& path, const std::string& key) const {
    const std::vector<double> c = jr::numbers(ctx, jr::require(ctx, j, path, key, "linear RGB in [0, 1]"), jr::join(path, key), 3);
    return Eigen::Vector3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
  }
  void save(TriMesh mesh, const Eigen::Vector3f& c, const std::string& rel) {
    mesh.base_color = c;
    lct::save_mesh_glb(mesh, dir / rel);
    written.push_back(rel + " (" + std::to_string(mesh.num_triangles()) + " triangles)");
  }
  void save_json(const ojson& j, const std::string& rel) {
    lct::write_text_atomic(dir / rel, jr::dump_pretty(j));
    written.push_back(rel);
  }
};

ojson vec(const Vec3& v) { return ojson::array({v.x(), v.y(), v.z()}); }

ojson revolute(const std::string& name, const Vec3& axis, const Vec3& point) {
  return {{"name", name}, {"type", "revolute"}, {"axis", vec(axis)}, {"point_m", vec(point)}};
}

/// Single-row engine: crankshaft along +y through the origin, cylinder axes
/// along +z at x = 0, the block cut open on its −y side (towards the cameras).
/// Crank angle 0: the first pin at top dead centre; a pin at phase φ sits at
/// (r sin φ, y_i, r cos φ). The zero configuration is assembled.
void inline_engine(Gen& g, const json& d) {
  const std::string name = jr::string(g.ctx, jr::require(g.ctx, d, "", "name", "the mechanism's name"), "name");
  const int seg = jr::integer_or(g.ctx, d, "", "segments", 32);
  if (seg < 32) jr::fail(g.ctx, "segments", "expected at least 32 segments around a cylinder");
  const double r = 0.5 * g.mm(d, "", "stroke_mm");
  const double l = g.mm(d, "", "rod_length_mm");
  const double bore = g.mm(d, "", "bore_mm");
  const double top = g.mm(d, "", "piston_top_above_pin_mm");
  const double skirt = g.mm(d, "", "piston_skirt_below_pin_mm");
  const double wrist_r = 0.5 * g.mm(d, "", "wrist_pin_diameter_mm");
  const double pin_r = 0.5 * g.mm(d, "", "crank_pin_diameter_mm");
  const double journal_r = 0.5 * g.mm(d, "", "journal_diameter_mm");
  const double web_t = g.mm(d, "", "web_thickness_mm");
  const double counter_r = g.mm(d, "", "counterweight_radius_mm");
  const double rod_w = g.mm(d, "", "rod_width_mm");
  const double rod_t = g.mm(d, "", "rod_thickness_mm");
  const double wall = g.mm(d, "", "block_wall_mm");
  const double spacing = jr::optional(d, "cylinder_spacing_mm") ? g.mm(d, "", "cylinder_spacing_mm") : 0.0;
  if (l <= r + pin_r + wrist_r) jr::fail(g.ctx, "rod_length_mm", "expected a rod longer than the crank radius plus both pin radii");
  const std::vector<double> phases = jr::numbers(g.ctx, jr::require(g.ctx, d, "", "pin_phases_deg", "one crank-pin phase per cylinder"), "pin_phases_deg");
  if (phases.empty()) jr::fail(g.ctx, "pin_phases_deg", "expected at least one cylinder");
  const Eigen::Vector3f white = g.color(d, "", "block_color");
  const Eigen::Vector3f black = g.color(d, "", "parts_color");
  jr::expect_object(g.ctx, d, "", {"format", "kind", "name", "description", "segments", "stroke_mm", "rod_length_mm", "bore_mm",
                                   "piston_top_above_pin_mm", "piston_skirt_below_pin_mm", "wrist_pin_diameter_mm", "crank_pin_diameter_mm",
                                   "journal_diameter_mm", "web_thickness_mm", "counterweight_radius_mm", "rod_width_mm", "rod_thickness_mm",
                                   "block_wall_mm", "cylinder_spacing_mm", "pin_phases_deg", "block_color", "parts_color"});
  const int n = static_cast<int>(phases.size());
  const Vec3 Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  const double gap = 1.0 * kMm;
  const double half_depth = 0.5 * bore + wall;  // liner outer radius
  const double rod_plane_y = 0.0;               // rods at y_i, web behind at y_i + web offset
  const double web_y = 0.5 * rod_t + gap + 0.5 * web_t;
  const double y_first = -0.5 * spacing * (n - 1);
  const double y_back = y_first + spacing * (n - 1) + std::max(half_depth, web_y + 0.5 * web_t + gap) + gap;
  const double swing = std::max(r + pin_r + 0.5 * rod_w, counter_r) + 3 * gap;
  const double liner_bottom = std::max(swing, l - r - skirt + 4 * kMm);
  const double liner_top = r + l + top + 2 * kMm;
  const double half_width = std::max(half_depth, swing) + wall;

  // Block: back wall, half liners (back halves), head, crankcase sides and bottom, bearings.
  TriMesh block;
  const double y_min = y_first - half_depth;
  const double y_max = y_back + wall;
  mg::add_box(block, Vec3(0, y_back + 0.5 * wall, 0.5 * (liner_top + wall - swing - wall)), Vec3(2 * half_width, wall, liner_top + swing + 2 * wall));
  for (int i = 0; i < n; ++i) {
    const double yi = y_first + spacing * i;
    mg::add_tube(block, Vec3(0, yi, liner_bottom), Vec3(0, yi, liner_top), 0.5 * bore + gap, half_depth, seg, 0.0, M_PI, Vec3::UnitX());
    (void)rod_plane_y;
  }
  mg::add_box(block, Vec3(0, 0.5 * (y_min + y_back), liner_top + 0.5 * wall), Vec3(2 * half_depth, y_back - y_min, wall));
  mg::add_box(block, Vec3(0, 0.5 * (y_min + y_back), -swing - 0.5 * wall), Vec3(2 * half_width, y_back - y_min, wall));
  for (int side : {-1, 1}) {
    mg::add_box(block, Vec3(side * (half_width - 0.5 * wall), 0.5 * (y_min + y_back), 0.5 * (liner_bottom - swing)),
                Vec3(wall, y_back - y_min, liner_bottom + swing));
  }
  mg::add_cylinder(block, Vec3(0, y_back - 4 * gap, 0), Vec3(0, y_max + 4 * gap, 0), journal_r + 0.5 * wall, seg);

  // Crankshaft: journals from the back wall through every web, one web and pin per cylinder.
  TriMesh crank;
  const double y_front_journal = y_first + web_y - 0.5 * web_t;
  mg::add_cylinder(crank, Vec3(0, y_front_journal, 0), Vec3(0, y_back, 0), journal_r, seg);
  ojson links = ojson::array();
  ojson constraints = ojson::array();
  ojson guess = ojson::object();
  links.push_back({{"name", "block"}, {"mesh", "meshes/block.glb"}, {"role", "static_occluder"}});
  links.push_back({{"name", "crank"}, {"parent", "block"}, {"mesh", "meshes/crank.glb"}, {"role", "tracked"},
                   {"joint", revolute("crank", Y, Vec3::Zero())}});
    for (int i = 0; i < n; ++i) {
    const double yi = y_first + spacing * i;
    const double phi = phases[static_cast<std::size_t>(i)] * M_PI / 180.0;
    const Vec3 P(r * std::sin(phi), yi, r * std::cos(phi));
    const Vec3 W(0, yi, r * std::cos(phi) + std::sqrt(l * l - r * r * std::sin(phi) * std::sin(phi)));
    const Vec3 axis_pt(0, yi, 0);
    const Vec3 web_c(0, yi + web_y, 0);
    const Vec3 pin_c(P.x(), yi + web_y, P.z());
    const Vec3 dir = (pin_c - web_c).normalized();
    mg::add_web(crank, web_c - counter_r * 0.35 * dir, counter_r, pin_c, pin_r + 4 * kMm, web_t, Y, seg);
    mg::add_cylinder(crank, Vec3(P.x(), yi - 0.5 * rod_t - gap, P.z()), pin_c, pin_r, seg);

    const std::string sfx = n == 1 ? "" : std::to_string(i + 1);
    TriMesh rod;
    mg::add_bar(rod, P, W, rod_w, rod_t, Y, seg);
    mg::add_cylinder(rod, P - 0.5 * rod_t * Y, P + 0.5 * rod_t * Y, pin_r + 0.45 * rod_w, seg);
    mg::add_cylinder(rod, W - 0.5 * rod_t * Y, W + 0.5 * rod_t * Y, wrist_r + 0.35 * rod_w, seg);
    g.save(rod, black, "meshes/rod" + sfx + ".glb");
    TriMesh piston;
    mg::add_cylinder(piston, Vec3(0, yi, W.z() - skirt), Vec3(0, yi, W.z() + top), 0.5 * bore - gap, seg);
    mg::add_cylinder(piston, W - (0.5 * bore) * Y, W + (0.5 * bore) * Y, wrist_r, seg);
    g.save(piston, black, "meshes/piston" + sfx + ".glb");

    links.push_back({{"name", "rod" + sfx}, {"parent", "crank"}, {"mesh", "meshes/rod" + sfx + ".glb"}, {"role", "tracked"},
                     {"joint", revolute("rod" + sfx, Y, P)}});
    links.push_back({{"name", "piston" + sfx}, {"parent", "rod" + sfx}, {"mesh", "meshes/piston" + sfx + ".glb"}, {"role", "tracked"},
                     {"joint", revolute("piston" + sfx, Y, W)}});
    constraints.push_back({{"name", "wrist_pin_on_axis" + sfx}, {"type", "point_on_line"}, {"link", "piston" + sfx}, {"point_m", vec(W)},
                           {"line", {{"link", "block"}, {"point_m", vec(axis_pt)}, {"direction", vec(Z)}}}});
    constraints.push_back({{"name", "crown_on_axis" + sfx}, {"type", "point_on_line"}, {"link", "piston" + sfx},
                           {"point_m", vec(Vec3(0, yi, W.z() + top))},
                           {"line", {{"link", "block"}, {"point_m", vec(axis_pt)}, {"direction", vec(Z)}}}});
    // Branch: the rod stays roughly upright (relative angle ≈ −crank), the piston upright.
    guess["rod" + sfx] = {{"offset_deg", 0.0}, {"gain", ojson::array({-1.0})}};
    guess["piston" + sfx] = {{"offset_deg", 0.0}, {"gain", ojson::array({0.0})}};
  }
  g.save(block, white, "meshes/block.glb");
  g.save(crank, black, "meshes/crank.glb");
  // Links in tree order: block, crank, then rod_i, piston_i pairs.
  ojson mech = {{"format", "lctrack-mechanism/1"},
               {"name", name},
               {"description", "generated by lctrack-meshgen from " + std::filesystem::path(g.ctx.file).filename().string() + "; do not edit, regenerate"},
               {"planar", true},
               {"links", links},
               {"constraints", constraints},
               {"assembly", {{"driving_joints", ojson::array({"crank"})}, {"guess", guess}}}};
  g.save_json(mech, "mechanism.json");
}

/// Lazy tongs (wardrobe lift, paper fig. 2-3) in the base x-y plane, joint
/// axes along +z, midline the base x axis. Two zig-zag chains a0..a{S+1} and
/// b0..b{S+1} start at the base origin; a0/b0 and a{S+1}/b{S+1} are half bars,
/// a1..aS / b1..bS full bars whose midpoints cross on the midline. Zero
/// configuration: stretched along +x (singular; the chains overlap).
void lazy_tongs(Gen& g, const json& d) {
  jr::expect_object(g.ctx, d, "", {"format", "kind", "name", "description", "segments", "stages", "bar_length_mm", "bar_width_mm",
                                   "bar_thickness_mm", "pin_diameter_mm", "bracket_mm", "bars_color", "bracket_color"});
  const std::string name = jr::string(g.ctx, jr::require(g.ctx, d, "", "name", "the mechanism's name"), "name");
  const int seg = jr::integer_or(g.ctx, d, "", "segments", 32);
  if (seg < 32) jr::fail(g.ctx, "segments", "expected at least 32 segments");
  const int S = jr::integer(g.ctx, jr::require(g.ctx, d, "", "stages", "the number of full crossing stages (>= 1)"), "stages");
  if (S < 1) jr::fail(g.ctx, "stages", "expected at least 1 stage");
  const double L = g.mm(d, "", "bar_length_mm");
  const double w = g.mm(d, "", "bar_width_mm");
  const double t = g.mm(d, "", "bar_thickness_mm");
  const double pin_r = 0.5 * g.mm(d, "", "pin_diameter_mm");
  const std::vector<double> bracket = jr::numbers(g.ctx, jr::require(g.ctx, d, "", "bracket_mm", "[x, y, z] size in mm"), "bracket_mm", 3);
  const Eigen::Vector3f bars = g.color(d, "", "bars_color");
  const Eigen::Vector3f bracket_c = g.color(d, "", "bracket_color");
  const Vec3 X = Vec3::UnitX(), Z = Vec3::UnitZ();

  TriMesh base;
  mg::add_box(base, Vec3(-0.5 * bracket[0] * kMm, 0, 0), Vec3(bracket[0], bracket[1], bracket[2]) * kMm);
  mg::add_cylinder(base, Vec3(0, 0, -1.6 * t), Vec3(0, 0, 1.6 * t), pin_r, seg);
  g.save(base, bracket_c, "meshes/bracket.glb");

  ojson links = ojson::array();
  ojson constraints = ojson::array();
  ojson guess = ojson::object();
  links.push_back({{"name", "bracket"}, {"mesh", "meshes/bracket.glb"}, {"role", "tracked"}});
  const ojson midline = {{"link", "bracket"}, {"point_m", vec(Vec3::Zero())}, {"direction", vec(X)}};
  for (const char chain : {'a', 'b'}) {
    const double layer = chain == 'a' ? 0.6 * t : -0.6 * t;  // the two chains in adjacent layers
    const double sign = chain == 'a' ? 1.0 : -1.0;
    std::string parent = "bracket";
    for (int k = 0; k <= S + 1; ++k) {
      const double x0 = k == 0 ? 0.0 : (k - 0.5) * L;
      const double x1 = k == S + 1 ? (S + 1) * L : (k + 0.5) * L;
      const std::string link = std::string(1, chain) + std::to_string(k);
      TriMesh bar;
      mg::add_bar(bar, Vec3(x0, 0, layer), Vec3(x1, 0, layer), w, t, Z, seg);
      mg::add_cylinder(bar, Vec3(x0, 0, layer - 0.5 * t), Vec3(x0, 0, layer + 0.5 * t + 0.4 * t), pin_r, seg);
      if (k >= 1 && k <= S) mg::add_cylinder(bar, Vec3(k * L, 0, layer - 0.5 * t - 0.2 * t), Vec3(k * L, 0, layer + 0.5 * t + 0.2 * t), pin_r, seg);
      g.save(bar, bars, "meshes/" + link + ".glb");
      links.push_back({{"name", link}, {"parent", parent}, {"mesh", "meshes/" + link + ".glb"}, {"role", "tracked"},
                       {"joint", revolute(link, Z, Vec3(x0, 0, 0))}});
      // Branch: bar k's absolute angle is ±(−1)^k φ, so its relative angle is ±2(−1)^k φ (±φ for k = 0).
      const double gain = k == 0 ? sign : sign * 2.0 * ((k % 2) ? -1.0 : 1.0);
      if (!(chain == 'a' && k == 0)) guess[link] = {{"offset_deg", 0.0}, {"gain", ojson::array({gain})}};
      if (k >= 1 && k <= S) {
        constraints.push_back({{"name", link + "_mid_on_midline"}, {"type", "point_on_line"}, {"link", link},
                               {"point_m", vec(Vec3(k * L, 0, 0))}, {"line", midline}});
      }
      parent = link;
    }
  }
  const std::string a_end = "a" + std::to_string(S + 1), b_end = "b" + std::to_string(S + 1);
  constraints.push_back({{"name", "end_on_midline"}, {"type", "point_on_line"}, {"link", a_end},
                         {"point_m", vec(Vec3((S + 1) * L, 0, 0))}, {"line", midline}});
  constraints.push_back({{"name", "ends_meet"}, {"type", "point_on_point"}, {"link", a_end}, {"point_m", vec(Vec3((S + 1) * L, 0, 0))},
                         {"other", {{"link", b_end}, {"point_m", vec(Vec3((S + 1) * L, 0, 0))}}}});
  ojson mech = {{"format", "lctrack-mechanism/1"},
               {"name", name},
               {"description", "generated by lctrack-meshgen from " + std::filesystem::path(g.ctx.file).filename().string() +
                                   " (" + std::to_string(S) + " stages); do not edit, regenerate"},
               {"planar", true},
               {"links", links},
               {"constraints", constraints},
               {"assembly", {{"driving_joints", ojson::array({"a0"})}, {"guess", guess}}}};
  g.save_json(mech, "mechanism.json");
}

/// Meshes listed as primitives (lengths in mm): cylinder, tube, box, bar, web.
void parts(Gen& g, const json& d) {
  jr::expect_object(g.ctx, d, "", {"format", "kind", "name", "description", "segments", "meshes"});
  const int seg = jr::integer_or(g.ctx, d, "", "segments", 32);
  if (seg < 32) jr::fail(g.ctx, "segments", "expected at least 32 segments");
  const json& meshes = jr::require(g.ctx, d, "", "meshes", "an array of {file, color, parts}");
  if (!meshes.is_array() || meshes.empty()) jr::fail(g.ctx, "meshes", "expected a non-empty array");
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const std::string mp = jr::join("meshes", m);
    jr::expect_object(g.ctx, meshes[m], mp, {"file", "color", "parts"});
    const std::string file = jr::string(g.ctx, jr::require(g.ctx, meshes[m], mp, "file", "an output .glb path"), jr::join(mp, "file"));
    const json& ps = jr::require(g.ctx, meshes[m], mp, "parts", "an array of primitives");
    if (!ps.is_array() || ps.empty()) jr::fail(g.ctx, jr::join(mp, "parts"), "expected a non-empty array of primitives");
    TriMesh mesh;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const std::string pp = jr::join(jr::join(mp, "parts"), i);
      const json& p = ps[i];
      const std::string type = jr::string(g.ctx, jr::require(g.ctx, p, pp, "type", "cylinder, tube, box, bar or web"), jr::join(pp, "type"));
      const auto point = [&](const char* key) { return Vec3(jr::vec3(g.ctx, jr::require(g.ctx, p, pp, key, "[x, y, z] in mm"), jr::join(pp, key)) * kMm); };
      if (type == "cylinder") {
        jr::expect_object(g.ctx, p, pp, {"type", "from_mm", "to_mm", "diameter_mm"});
        mg::add_cylinder(mesh, point("from_mm"), point("to_mm"), 0.5 * g.mm(p, pp, "diameter_mm"), seg);
      } else if (type == "box") {
        jr::expect_object(g.ctx, p, pp, {"type", "center_mm", "size_mm"});
        mg::add_box(mesh, point("center_mm"), point("size_mm"));
      } else if (type == "bar") {
        jr::expect_object(g.ctx, p, pp, {"type", "from_mm", "to_mm", "width_mm", "thickness_mm", "normal"});
        mg::add_bar(mesh, point("from_mm"), point("to_mm"), g.mm(p, pp, "width_mm"), g.mm(p, pp, "thickness_mm"),
                    jr::direction(g.ctx, jr::require(g.ctx, p, pp, "normal", "the plate normal"), jr::join(pp, "normal")), seg);
      } else if (type == "web") {
        jr::expect_object(g.ctx, p, pp, {"type", "from_mm", "to_mm", "from_diameter_mm", "to_diameter_mm", "thickness_mm", "normal"});
        mg::add_web(mesh, point("from_mm"), 0.5 * g.mm(p, pp, "from_diameter_mm"), point("to_mm"), 0.5 * g.mm(p, pp, "to_diameter_mm"),
                    g.mm(p, pp, "thickness_mm"), jr::direction(g.ctx, jr::require(g.ctx, p, pp, "normal", "the plate normal"), jr::join(pp, "normal")), seg);
      } else if (type == "tube") {
        jr::expect_object(g.ctx, p, pp, {"type", "from_mm", "to_mm", "inner_diameter_mm", "outer_diameter_mm", "arc_deg", "reference"});
        const std::vector<double> arc = jr::numbers(g.ctx, jr::require(g.ctx, p, pp, "arc_deg", "[from, to] in degrees"), jr::join(pp, "arc_deg"), 2);
        mg::add_tube(mesh, point("from_mm"), point("to_mm"), 0.5 * g.mm(p, pp, "inner_diameter_mm"), 0.5 * g.mm(p, pp, "outer_diameter_mm"), seg,
                     arc[0] * M_PI / 180, arc[1] * M_PI / 180,
                     jr::direction(g.ctx, jr::require(g.ctx, p, pp, "reference", "the direction of angle 0"), jr::join(pp, "reference")));
      } else {
        jr::fail(g.ctx, jr::join(pp, "type"), "expected cylinder, tube, box, bar or web, got \"" + type + "\"");
      }
    }
    g.save(mesh, g.color(meshes[m], mp, "color"), file);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: lctrack-meshgen DIMS.json  (writes meshes/ and, for engines and lazy tongs, mechanism.json beside it)\n";
    return 2;
  }
  try {
    const std::filesystem::path path = argv[1];
    std::vector<std::string> warnings;
    Gen g{jr::Context{path.string(), &warnings}, std::filesystem::absolute(path).parent_path(), {}};
    const json d = jr::parse_file(path);
    if (!d.is_object()) jr::fail(g.ctx, "", "expected an object");
    const std::string fmt = jr::string(g.ctx, jr::require(g.ctx, d, "", "format", "\"lctrack-meshgen/1\""), "format");
    if (fmt != "lctrack-meshgen/1") jr::fail(g.ctx, "format", "expected \"lctrack-meshgen/1\"");
    const std::string kind = jr::string(g.ctx, jr::require(g.ctx, d, "", "kind", "inline_engine, lazy_tongs or parts"), "kind");
    if (kind == "inline_engine") {
      inline_engine(g, d);
    } else if (kind == "lazy_tongs") {
      lazy_tongs(g, d);
    } else if (kind == "parts") {
      parts(g, d);
    } else {
      jr::fail(g.ctx, "kind", "expected inline_engine, lazy_tongs or parts, got \"" + kind + "\"");
    }
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
    for (const auto& w : g.written) std::cout << "wrote " << (g.dir / w).string() << "\n";
    return 0;
  } catch (const lct::InputError& e) {
    std::cerr << "lctrack-meshgen: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lctrack-meshgen: failed: " << e.what() << "\n";
    return 1;
  }
}
