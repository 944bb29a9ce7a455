#include "scenarios/mechanism_io.hpp"

#include <cmath>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/mesh_io.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/mechanism_json.hpp"

namespace lct {
namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;
namespace jr = json_read;

constexpr double kDeg = M_PI / 180.0;

// A link's mesh transform: the keys its reader and writer share.
constexpr const char* kMeshTransform = "mesh_transform";
constexpr const char* kMeshScale = "scale";
constexpr const char* kMeshRotation = "rotation_rpy_deg";
constexpr const char* kMeshTranslation = "translation_m";
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string name_list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

/// A link name that is safe as a file name: synth copies the link's mesh to
/// DIR/meshes/<link>_<file> (or DIR/meshes/<link>/), so '/', '..' or a
/// leading '.' would write outside meshes/ or hide the copy.
bool is_safe_link_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || name[0] == '.') return false;
  for (const char ch : name)
    if (!is_link_name_char(ch)) return false;
  return true;
}


/// [lo, hi] in the display unit (deg or mm), null for an open side.
std::pair<double, double> parse_limits(const jr::Context& ctx, const json& j, const std::string& path, double scale) {
  if (!j.is_array() || j.size() != 2) jr::fail(ctx, path, "expected [lower, upper] (null for an open side)");
  const double lo = j[0].is_null() ? -kInf : jr::number(ctx, j[0], jr::join(path, 0)) * scale;
  const double hi = j[1].is_null() ? kInf : jr::number(ctx, j[1], jr::join(path, 1)) * scale;
  if (lo > hi) jr::fail(ctx, path, "expected lower <= upper");
  return {lo, hi};
}

Joint parse_joint(const jr::Context& ctx, const json& j, const std::string& path, const std::string& link_name) {
  jr::expect_object(ctx, j, path, {"name", "type", "axis", "point_m", "limits_deg", "limits_mm"});
  Joint joint;
  joint.name = jr::string_or(ctx, j, path, "name", link_name);
  const std::string type = jr::string(ctx, jr::require(ctx, j, path, "type", "\"revolute\" or \"prismatic\""), jr::join(path, "type"));
  const Vec3 axis = jr::direction(ctx, jr::require(ctx, j, path, "axis", "a non-zero 3-vector"), jr::join(path, "axis"));
  if (type == "revolute") {
    joint.type = JointType::kRevolute;
    const Vec3 point = jr::vec3(ctx, jr::require(ctx, j, path, "point_m", "a point on the axis in metres (base frame, zero configuration)"), jr::join(path, "point_m"));
    joint.xi = revolute_twist(axis, point);
    if (jr::optional(j, "limits_mm")) jr::fail(ctx, jr::join(path, "limits_mm"), "a revolute joint takes \"limits_deg\"");
    if (const json* l = jr::optional(j, "limits_deg")) std::tie(joint.lower, joint.upper) = parse_limits(ctx, *l, jr::join(path, "limits_deg"), kDeg);
  } else if (type == "prismatic") {
    joint.type = JointType::kPrismatic;
    joint.xi = prismatic_twist(axis);
    if (jr::optional(j, "point_m")) jr::fail(ctx, jr::join(path, "point_m"), "a prismatic joint has no axis point (expected only \"axis\")");
    if (jr::optional(j, "limits_deg")) jr::fail(ctx, jr::join(path, "limits_deg"), "a prismatic joint takes \"limits_mm\"");
    if (const json* l = jr::optional(j, "limits_mm")) std::tie(joint.lower, joint.upper) = parse_limits(ctx, *l, jr::join(path, "limits_mm"), 1e-3);
  } else {
    jr::fail(ctx, jr::join(path, "type"), "expected \"revolute\" or \"prismatic\", got \"" + type + "\"");
  }
  return joint;
}

MeshTransform parse_mesh_transform(const jr::Context& ctx, const json& j, const std::string& path) {
  jr::expect_object(ctx, j, path, {kMeshScale, kMeshRotation, kMeshTranslation});
  MeshTransform t;
  if (const json* s = jr::optional(j, kMeshScale)) {
    const std::string sp = jr::join(path, kMeshScale);
    if (s->is_array()) {
      const std::vector<double> v = jr::numbers(ctx, *s, sp, 3);
      t.scale = Eigen::Vector3d(v[0], v[1], v[2]);
    } else if (s->is_number()) {
      t.scale.setConstant(jr::number(ctx, *s, sp));
    } else {
      jr::fail(ctx, sp, "expected a number or [sx, sy, sz] (file units to metres, e.g. 0.001 for a mesh in millimetres)");
    }
    if (!(t.scale.array() > 0.0).all()) {
      jr::fail(ctx, sp, "expected positive scale factors (file units to metres, e.g. 0.001 for a mesh in millimetres)");
    }
  }
  if (const json* r = jr::optional(j, kMeshRotation)) t.rotation_rpy_deg = jr::vec3(ctx, *r, jr::join(path, kMeshRotation));
  if (const json* tr = jr::optional(j, kMeshTranslation)) t.translation_m = jr::vec3(ctx, *tr, jr::join(path, kMeshTranslation));
  return t;
}

int find_link(const jr::Context& ctx, const std::map<std::string, int>& index, const std::vector<std::string>& names,
              const json& j, const std::string& path) {
  const std::string name = jr::string(ctx, j, path);
  const auto it = index.find(name);
  if (it == index.end()) jr::fail(ctx, path, "unknown link '" + name + "' (expected one of: " + name_list(names) + ")");
  return it->second;
}

}  // namespace

LinkRole parse_link_role(const jr::Context& ctx, const json& link, const std::string& path) {
  const std::string role = jr::string_or(ctx, link, path, "role", "tracked");
  if (role == "tracked") return LinkRole::kTracked;
  if (role == "static_occluder") return LinkRole::kStaticOccluder;
  if (role == "hidden") return LinkRole::kHidden;
  jr::fail(ctx, jr::join(path, "role"), "expected \"tracked\", \"static_occluder\" or \"hidden\", got \"" + role + "\"");
}

const char* link_role_name(LinkRole role) {
  switch (role) {
    case LinkRole::kTracked: return "tracked";
    case LinkRole::kStaticOccluder: return "static_occluder";
    case LinkRole::kHidden: return "hidden";
  }
  return "tracked";
}

Vec3 parse_link_color(const jr::Context& ctx, const json& color, const std::string& path) {
  const std::vector<double> rgb = jr::numbers(ctx, color, path, 3);
  for (double v : rgb)
    if (v < 0.0 || v > 1.0) jr::fail(ctx, path, "expected linear RGB components in [0, 1]");
  return Vec3(rgb[0], rgb[1], rgb[2]);
}

ojson mesh_transform_to_json(const MeshTransform& t) {
  ojson j = ojson::object();
  if (t.scale != Eigen::Vector3d::Ones()) {
    j[kMeshScale] = t.scale.x() == t.scale.y() && t.scale.y() == t.scale.z() ? ojson(t.scale.x())
                                                                             : ojson::array({t.scale.x(), t.scale.y(), t.scale.z()});
  }
  if (!t.rotation_rpy_deg.isZero(0.0)) j[kMeshRotation] = json_read::to_array(t.rotation_rpy_deg);
  if (!t.translation_m.isZero(0.0)) j[kMeshTranslation] = json_read::to_array(t.translation_m);
  return j;
}

bool is_link_name_char(char ch) {
  return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '.';
}

VecX AssemblySpec::initial_guess(const VecX& driving_values) const {
  if (driving_values.size() != static_cast<Eigen::Index>(driving_joints.size())) {
    throw InputError("assembly: expected " + std::to_string(driving_joints.size()) + " driving values, got " +
                     std::to_string(driving_values.size()));
  }
  if (continuation) return guess_offset;
  VecX theta = guess_offset + guess_gain * driving_values;
  for (std::size_t d = 0; d < driving_joints.size(); ++d) theta[driving_joints[d]] = driving_values[static_cast<Eigen::Index>(d)];
  return theta;
}

int MechanismModel::link_index(const std::string& name) const {
  for (int k = 0; k < mechanism.num_links(); ++k)
    if (mechanism.links[static_cast<std::size_t>(k)].name == name) return k;
  return -1;
}

int MechanismModel::joint_index(const std::string& name) const {
  for (int j = 0; j < mechanism.num_joints(); ++j)
    if (mechanism.joints[static_cast<std::size_t>(j)].name == name) return j;
  return -1;
}

MechanismModel parse_mechanism_json(const jr::Context& ctx, const json& j, const std::string& path,
                                    const std::filesystem::path& base_dir) {
  jr::expect_object(ctx, j, path, {"format", "name", "planar", "links", "constraints", "assembly", "description"});
  if (const json* f = jr::optional(j, "format")) {
    const std::string fmt = jr::string(ctx, *f, jr::join(path, "format"));
    if (fmt != "lctrack-mechanism/1") jr::fail(ctx, jr::join(path, "format"), "expected \"lctrack-mechanism/1\", got \"" + fmt + "\"");
  }
  MechanismModel model;
  Mechanism& mech = model.mechanism;
  mech.name = jr::string(ctx, jr::require(ctx, j, path, "name", "the mechanism's name"), jr::join(path, "name"));
  mech.planar = jr::boolean_or(ctx, j, path, "planar", false);

  const std::string links_path = jr::join(path, "links");
  const json& links = jr::require(ctx, j, path, "links", "an array of links, the base first");
  if (!links.is_array() || links.empty()) jr::fail(ctx, links_path, "expected a non-empty array of links, the base first");

  // Names first, so parents and constraints can refer to any link.
  std::vector<std::string> names;
  std::map<std::string, int> index;
  for (std::size_t k = 0; k < links.size(); ++k) {
    const std::string lp = jr::join(links_path, k);
    if (!links[k].is_object()) jr::fail(ctx, lp, "expected a link object");
    const std::string name = jr::string(ctx, jr::require(ctx, links[k], lp, "name", "the link's name"), jr::join(lp, "name"));
    if (!is_safe_link_name(name)) {
      jr::fail(ctx, jr::join(lp, "name"),
               "expected 1..64 letters, digits, '_', '-' or '.' not starting with '.' (a link's name also names its mesh's copy "
               "in a sequence's meshes/), got '" + name + "'");
    }
    if (index.count(name)) jr::fail(ctx, jr::join(lp, "name"), "duplicate link name '" + name + "' (expected unique names)");
    index[name] = static_cast<int>(k);
    names.push_back(name);
  }
  // Parent indices (by name), then cycle / order checks.
  std::vector<int> parent(links.size(), -1);
  for (std::size_t k = 0; k < links.size(); ++k) {
    const std::string lp = jr::join(links_path, k);
    const json* p = jr::optional(links[k], "parent");
    if (k == 0) {
      if (p) jr::fail(ctx, jr::join(lp, "parent"), "the first link is the base (root) and has no parent");
      continue;
    }
    if (!p) jr::fail(ctx, jr::join(lp, "parent"), "missing required field (expected the name of the parent link; only the first link, the base, has none)");
    parent[k] = find_link(ctx, index, names, *p, jr::join(lp, "parent"));
  }
  for (std::size_t k = 1; k < links.size(); ++k) {
    // Walk up: reaching k again is a cycle; a parent listed later is an order error.
    std::vector<int> seen{static_cast<int>(k)};
    int cur = parent[k];
    while (cur > 0) {
      if (cur == static_cast<int>(k)) {
        std::string loop = names[k];
        for (std::size_t s = 1; s < seen.size(); ++s) loop += " -> " + names[static_cast<std::size_t>(seen[s])];
        jr::fail(ctx, jr::join(jr::join(links_path, k), "parent"),
                 "the parents form a cycle (" + loop + " -> " + names[k] + "); expected a tree rooted at the base '" + names[0] + "'");
      }
      if (seen.size() > links.size()) break;
      seen.push_back(cur);
      cur = parent[static_cast<std::size_t>(cur)];
    }
  }
  for (std::size_t k = 1; k < links.size(); ++k) {
    if (parent[k] >= static_cast<int>(k)) {
      jr::fail(ctx, jr::join(jr::join(links_path, k), "parent"),
               "parent '" + names[static_cast<std::size_t>(parent[k])] + "' is listed after '" + names[k] +
                   "' (expected parents before their children)");
    }
  }

  for (std::size_t k = 0; k < links.size(); ++k) {
    const std::string lp = jr::join(links_path, k);
    const json& lj = links[k];
    jr::expect_object(ctx, lj, lp, {"name", "parent", "mesh", kMeshTransform, "color", "role", "pose_zero", "joint", "description"});
    Link link;
    link.name = names[k];
    link.parent = parent[k];
    link.role = parse_link_role(ctx, lj, lp);
    if (const json* pz = jr::optional(lj, "pose_zero")) link.T_base_link_zero = jr::pose(ctx, *pz, jr::join(lp, "pose_zero"));
    mech.links.push_back(link);

    TriMesh mesh;
    cv::Mat texture;
    std::filesystem::path mesh_file;
    MeshTransform mesh_transform;
    const json* mt = jr::optional(lj, kMeshTransform);
    if (mt) mesh_transform = parse_mesh_transform(ctx, *mt, jr::join(lp, kMeshTransform));
    if (const json* m = jr::optional(lj, "mesh")) {
      const std::string rel = jr::string(ctx, *m, jr::join(lp, "mesh"));
      mesh_file = std::filesystem::absolute(base_dir / rel).lexically_normal();
      try {
        mesh = load_mesh(mesh_file, &texture);
      } catch (const InputError& e) {
        jr::fail(ctx, jr::join(lp, "mesh"), std::string("expected a mesh file with triangles: ") + e.what());
      }
      apply_mesh_transform(mesh_transform, mesh);
      try {
        check_mesh(mesh, mesh_file.string() + " after the mesh transform");  // e.g. a scale that overflows float
      } catch (const InputError& e) {
        jr::fail(ctx, jr::join(lp, kMeshTransform), e.what());
      }
    } else if (link.role != LinkRole::kHidden) {
      jr::fail(ctx, jr::join(lp, "mesh"), "missing required field (expected a .glb, .gltf, .obj, .ply or .stl file; only \"hidden\" links may have none)");
    } else if (mt) {
      jr::fail(ctx, jr::join(lp, kMeshTransform), "a link without a \"mesh\" has nothing to transform (expected \"mesh\" too)");
    }
    bool color_given = false;
    if (const json* c = jr::optional(lj, "color")) {
      mesh.base_color = parse_link_color(ctx, *c, jr::join(lp, "color")).cast<float>();
      color_given = true;
    }
    model.link_meshes.push_back(std::move(mesh));
    model.link_textures.push_back(std::move(texture));
    model.link_mesh_files.push_back(mesh_file);
    model.link_mesh_transforms.push_back(mesh_transform);
    model.link_color_given.push_back(color_given);

    const json* jj = jr::optional(lj, "joint");
    if (k == 0) {
      if (jj) jr::fail(ctx, jr::join(lp, "joint"), "the base (first link) has no joint");
      continue;
    }
    if (!jj) jr::fail(ctx, jr::join(lp, "joint"), "missing required field (expected the joint to the parent: type, axis, point_m)");
    try {
      mech.joints.push_back(parse_joint(ctx, *jj, jr::join(lp, "joint"), link.name));
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (what.rfind(ctx.file, 0) == 0) throw;
      jr::fail(ctx, jr::join(lp, "joint"), what);  // from revolute_twist / prismatic_twist
    }
  }
  for (std::size_t a = 0; a < mech.joints.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      if (mech.joints[a].name == mech.joints[b].name) {
        jr::fail(ctx, jr::join(jr::join(jr::join(links_path, a + 1), "joint"), "name"), "duplicate joint name '" + mech.joints[a].name + "' (expected unique names)");
      }

  if (const json* cs = jr::optional(j, "constraints")) {
    const std::string cp = jr::join(path, "constraints");
    if (!cs->is_array()) jr::fail(ctx, cp, "expected an array of constraints");
    for (std::size_t c = 0; c < cs->size(); ++c) {
      const std::string p = jr::join(cp, c);
      const json& cj = (*cs)[c];
      jr::expect_object(ctx, cj, p, {"name", "type", "link", "point_m", "line", "other", "description"});
      Constraint con;
      con.name = jr::string_or(ctx, cj, p, "name", "constraint" + std::to_string(c));
      const std::string type = jr::string(ctx, jr::require(ctx, cj, p, "type", "\"point_on_line\" or \"point_on_point\""), jr::join(p, "type"));
      con.link_a = find_link(ctx, index, names, jr::require(ctx, cj, p, "link", "the name of the link carrying the point"), jr::join(p, "link"));
      con.p_a = jr::vec3(ctx, jr::require(ctx, cj, p, "point_m", "the point in the link's frame, metres"), jr::join(p, "point_m"));
      if (type == "point_on_line") {
        con.type = ConstraintType::kPointOnLine;
        const std::string lp = jr::join(p, "line");
        const json& lj = jr::require(ctx, cj, p, "line", "{\"link\", \"point_m\", \"direction\"}");
        jr::expect_object(ctx, lj, lp, {"link", "point_m", "direction"});
        con.link_b = find_link(ctx, index, names, jr::require(ctx, lj, lp, "link", "the link the line is fixed to"), jr::join(lp, "link"));
        const Vec3 q = jr::vec3(ctx, jr::require(ctx, lj, lp, "point_m", "a point of the line in metres"), jr::join(lp, "point_m"));
        const Vec3 d = jr::direction(ctx, jr::require(ctx, lj, lp, "direction", "a non-zero 3-vector"), jr::join(lp, "direction"));
        con.line_b = PluckerLine::from_point_direction(q, d);
        if (jr::optional(cj, "other")) jr::fail(ctx, jr::join(p, "other"), "a point_on_line constraint takes \"line\", not \"other\"");
      } else if (type == "point_on_point") {
        con.type = ConstraintType::kPointOnPoint;
        const std::string op = jr::join(p, "other");
        const json& oj = jr::require(ctx, cj, p, "other", "{\"link\", \"point_m\"}");
        jr::expect_object(ctx, oj, op, {"link", "point_m"});
        con.link_b = find_link(ctx, index, names, jr::require(ctx, oj, op, "link", "the other link"), jr::join(op, "link"));
        con.p_b = jr::vec3(ctx, jr::require(ctx, oj, op, "point_m", "the point in the other link's frame, metres"), jr::join(op, "point_m"));
        if (jr::optional(cj, "line")) jr::fail(ctx, jr::join(p, "line"), "a point_on_point constraint takes \"other\", not \"line\"");
      } else {
        jr::fail(ctx, jr::join(p, "type"), "expected \"point_on_line\" or \"point_on_point\", got \"" + type + "\"");
      }
      if (con.link_a == con.link_b) jr::fail(ctx, p, "expected two different links (a constraint of a link with itself holds trivially)");
      mech.constraints.push_back(con);
    }
  }

  // Assembly: driving joints and the deterministic guess.
  const int nj = mech.num_joints();
  model.assembly.guess_offset = VecX::Zero(nj);
  if (const json* aj = jr::optional(j, "assembly")) {
    const std::string ap = jr::join(path, "assembly");
    jr::expect_object(ctx, *aj, ap, {"driving_joints", "guess", "continuation"});
    model.assembly.continuation = jr::boolean_or(ctx, *aj, ap, "continuation", false);
    const json& dj = jr::require(ctx, *aj, ap, "driving_joints", "an array of joint names");
    if (!dj.is_array()) jr::fail(ctx, jr::join(ap, "driving_joints"), "expected an array of joint names");
    for (std::size_t d = 0; d < dj.size(); ++d) {
      const std::string dp = jr::join(jr::join(ap, "driving_joints"), d);
      const std::string name = jr::string(ctx, dj[d], dp);
      const int ji = model.joint_index(name);
      if (ji < 0) {
        std::vector<std::string> jn;
        for (const auto& jt : mech.joints) jn.push_back(jt.name);
        jr::fail(ctx, dp, "unknown joint '" + name + "' (expected one of: " + name_list(jn) + ")");
      }
      model.assembly.driving_joints.push_back(ji);
    }
    const auto nd = static_cast<Eigen::Index>(model.assembly.driving_joints.size());
    model.assembly.guess_gain = MatX::Zero(nj, nd);
    if (const json* gj = jr::optional(*aj, "guess")) {
      const std::string gp = jr::join(ap, "guess");
      if (!gj->is_object()) jr::fail(ctx, gp, "expected an object {joint name: {\"offset_deg\"|\"offset_mm\", \"gain\"}}");
      for (auto it = gj->begin(); it != gj->end(); ++it) {
        const std::string ep = jr::join(gp, it.key());
        const int ji = model.joint_index(it.key());
        if (ji < 0) jr::fail(ctx, ep, "unknown joint '" + it.key() + "'");
        jr::expect_object(ctx, it.value(), ep, {"offset_deg", "offset_mm", "gain"});
        const bool revolute = mech.joints[static_cast<std::size_t>(ji)].type == JointType::kRevolute;
        if (revolute && jr::optional(it.value(), "offset_mm")) jr::fail(ctx, jr::join(ep, "offset_mm"), "a revolute joint takes \"offset_deg\"");
        if (!revolute && jr::optional(it.value(), "offset_deg")) jr::fail(ctx, jr::join(ep, "offset_deg"), "a prismatic joint takes \"offset_mm\"");
        model.assembly.guess_offset[ji] = revolute ? jr::number_or(ctx, it.value(), ep, "offset_deg", 0.0) * kDeg
                                                   : jr::number_or(ctx, it.value(), ep, "offset_mm", 0.0) * 1e-3;
        if (const json* g = jr::optional(it.value(), "gain"); g && model.assembly.continuation) {
          jr::fail(ctx, jr::join(ep, "gain"), "with \"continuation\": true the guess is a fixed reference configuration (expected no gains)");
        }
        if (const json* g = jr::optional(it.value(), "gain")) {
          const std::vector<double> gain = jr::numbers(ctx, *g, jr::join(ep, "gain"), static_cast<int>(nd));
          for (Eigen::Index d = 0; d < nd; ++d) model.assembly.guess_gain(ji, d) = gain[static_cast<std::size_t>(d)];
        }
      }
    }
  } else {
    model.assembly.guess_gain = MatX::Zero(nj, 0);
  }

  try {
    validate(mech);
  } catch (const std::invalid_argument& e) {
    jr::fail(ctx, path, e.what());
  }
  return model;
}

nlohmann::ordered_json mechanism_to_json(const MechanismModel& model, const std::filesystem::path& dir) {
  const Mechanism& mech = model.mechanism;
  ojson j;
  j["format"] = "lctrack-mechanism/1";
  j["name"] = mech.name;
  j["planar"] = mech.planar;
  ojson links = ojson::array();
  for (int k = 0; k < mech.num_links(); ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const Link& link = mech.links[ks];
    ojson lj;
    lj["name"] = link.name;
    if (k > 0) lj["parent"] = mech.links[static_cast<std::size_t>(link.parent)].name;
    lj["role"] = link_role_name(link.role);
    if (ks < model.link_mesh_files.size() && !model.link_mesh_files[ks].empty()) {
      lj["mesh"] = std::filesystem::proximate(model.link_mesh_files[ks], dir).generic_string();
      if (ks < model.link_mesh_transforms.size() && !model.link_mesh_transforms[ks].is_identity()) {
        lj[kMeshTransform] = mesh_transform_to_json(model.link_mesh_transforms[ks]);
      }
    }
    if (ks < model.link_color_given.size() && model.link_color_given[ks]) {
      const Eigen::Vector3f& c = model.link_meshes[ks].base_color;
      lj["color"] = ojson::array({c.x(), c.y(), c.z()});
    }
    if (!link.T_base_link_zero.isApprox(SE3::Identity(), 0.0)) lj["pose_zero"] = json_read::to_pose(link.T_base_link_zero);
    if (k > 0) {
      const Joint& joint = mech.joints[static_cast<std::size_t>(Mechanism::joint_of_link(k))];
      ojson jj;
      jj["name"] = joint.name;
      const Vec3 w = joint.xi.head<3>(), v = joint.xi.tail<3>();
      const bool revolute = joint.type == JointType::kRevolute;
      jj["type"] = revolute ? "revolute" : "prismatic";
      jj["axis"] = json_read::to_array(revolute ? w : v);
      if (revolute) jj["point_m"] = json_read::to_array(w.cross(v));  // the axis point closest to the origin
      const double scale = revolute ? 1.0 / kDeg : 1e3;
      if (std::isfinite(joint.lower) || std::isfinite(joint.upper)) {
        ojson lim = ojson::array();
        lim.push_back(std::isfinite(joint.lower) ? ojson(joint.lower * scale) : ojson(nullptr));
        lim.push_back(std::isfinite(joint.upper) ? ojson(joint.upper * scale) : ojson(nullptr));
        jj[revolute ? "limits_deg" : "limits_mm"] = lim;
      }
      lj["joint"] = jj;
    }
    links.push_back(lj);
  }
  j["links"] = links;
  ojson cons = ojson::array();
  for (const Constraint& c : mech.constraints) {
    ojson cj;
    cj["name"] = c.name;
    cj["link"] = mech.links[static_cast<std::size_t>(c.link_a)].name;
    cj["point_m"] = json_read::to_array(c.p_a);
    const std::string other = mech.links[static_cast<std::size_t>(c.link_b)].name;
    if (c.type == ConstraintType::kPointOnLine) {
      cj["type"] = "point_on_line";
      cj["line"] = {{"link", other}, {"point_m", json_read::to_array(point_on_line(c.line_b))}, {"direction", json_read::to_array(c.line_b.n)}};
    } else {
      cj["type"] = "point_on_point";
      cj["other"] = {{"link", other}, {"point_m", json_read::to_array(c.p_b)}};
    }
    cons.push_back(cj);
  }
  j["constraints"] = cons;
  if (!model.assembly.driving_joints.empty()) {
    ojson aj;
    ojson dj = ojson::array();
    for (int d : model.assembly.driving_joints) dj.push_back(mech.joints[static_cast<std::size_t>(d)].name);
    aj["driving_joints"] = dj;
    if (model.assembly.continuation) aj["continuation"] = true;
    ojson guess = ojson::object();
    for (int ji = 0; ji < mech.num_joints(); ++ji) {
      const bool revolute = mech.joints[static_cast<std::size_t>(ji)].type == JointType::kRevolute;
      ojson g;
      g[revolute ? "offset_deg" : "offset_mm"] = model.assembly.guess_offset[ji] * (revolute ? 1.0 / kDeg : 1e3);
      if (!model.assembly.continuation) {
        ojson gain = ojson::array();
        for (Eigen::Index d = 0; d < model.assembly.guess_gain.cols(); ++d) gain.push_back(model.assembly.guess_gain(ji, d));
        g["gain"] = gain;
      }
      guess[mech.joints[static_cast<std::size_t>(ji)].name] = g;
    }
    aj["guess"] = guess;
    j["assembly"] = aj;
  }
  return j;
}

MechanismModel load_mechanism(const std::filesystem::path& path, std::vector<std::string>* warnings) {
  const json j = json_read::parse_file(path);
  const json_read::Context ctx{path.string(), warnings};
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  // A scenario or tracking model file stands for its mechanism (e.g. `eval
  // --model scenario.json`). (Compared as JSON: json::value would throw a
  // type_error for a "format" that is no string.)
  const auto holds_a_mechanism = [](const json& f) {
    return f.is_object() && f.contains("format") &&
           (f["format"] == kScenarioFormat || f["format"] == kTrackingModelFormat);
  };
  if (holds_a_mechanism(j)) {
    const json& m = jr::require(ctx, j, "", "mechanism", "a mechanism file name or an embedded mechanism object");
    if (!m.is_string()) return parse_mechanism_json(ctx, m, "mechanism", dir);
    const std::filesystem::path file = dir / m.get<std::string>();
    const json mj = json_read::parse_file(file);
    if (holds_a_mechanism(mj)) {  // a loop would recurse for ever
      throw InputError(path.string() + ": mechanism: " + file.string() + " is a " + mj["format"].get<std::string>() +
                       " file (expected a mechanism file, \"lctrack-mechanism/1\")");
    }
    return parse_mechanism_json(json_read::Context{file.string(), warnings}, mj, "", file.parent_path());
  }
  return parse_mechanism_json(ctx, j, "", dir);
}

void save_mechanism(const MechanismModel& model, const std::filesystem::path& path) {
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  write_text_atomic(path, json_read::dump_pretty(mechanism_to_json(model, dir)));
}

}  // namespace lct
