#include "scenarios/bop_io.hpp"

#include <cstdio>
#include <set>

#include "core/error.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"
#include "scenarios/mechanism_json.hpp"

namespace lct::bop {
namespace fs = std::filesystem;
namespace jr = json_read;
using ojson = nlohmann::ordered_json;

namespace {

constexpr double kMmPerM = 1000.0;

ojson row_major(const Mat3& R) {
  ojson a = ojson::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(R(r, c));
  return a;
}

ojson mm(const Vec3& t_m) { return ojson::array({t_m.x() * kMmPerM, t_m.y() * kMmPerM, t_m.z() * kMmPerM}); }

ojson box(const std::array<int, 4>& b) { return ojson::array({b[0], b[1], b[2], b[3]}); }

/// Object ids and the like: a JSON key of decimal digits naming an int in [lo, hi].
int id_key(const jr::Context& ctx, const std::string& key, const std::string& path, int lo, int hi) {
  bool digits = !key.empty() && key.size() <= 7;
  for (char c : key) digits = digits && c >= '0' && c <= '9';
  const int value = digits ? std::stoi(key) : -1;
  if (!digits || value < lo || value > hi || (key.size() > 1 && key[0] == '0')) {
    jr::fail(ctx, path, "expected an object id " + std::to_string(lo) + ".." + std::to_string(hi) +
                            " as the key, got '" + key + "'");
  }
  return value;
}

}  // namespace

std::string six_digits(int id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", id);
  return buf;
}

std::string model_file_name(int obj_id) { return "obj_" + six_digits(obj_id) + ".ply"; }

std::string mask_file_name(int image_id, int gt_id) { return six_digits(image_id) + "_" + six_digits(gt_id) + ".png"; }

std::string fnv1a64_hex(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::map<int, ModelInfo> read_models_info(const fs::path& path) {
  std::map<int, ModelInfo> out;
  if (!fs::exists(path)) return out;
  std::vector<std::string> warnings;
  const jr::Context ctx{path.string(), &warnings};
  const jr::json root = jr::parse_file(path);
  if (!root.is_object()) jr::fail(ctx, "", "expected an object of object ids");
  for (auto it = root.begin(); it != root.end(); ++it) {
    const int id = id_key(ctx, it.key(), it.key(), 1, 999999);
    const std::string& p = it.key();
    ModelInfo m;
    m.diameter = jr::number(ctx, jr::require(ctx, it.value(), p, keys::kDiameter, "the diameter in mm"),
                            jr::join(p, keys::kDiameter));
    for (int a = 0; a < 3; ++a) {
      m.min[a] = jr::number(ctx, jr::require(ctx, it.value(), p, keys::kMin[a], "mm"), jr::join(p, keys::kMin[a]));
      m.size[a] = jr::number(ctx, jr::require(ctx, it.value(), p, keys::kSize[a], "mm"), jr::join(p, keys::kSize[a]));
    }
    out[id] = m;
  }
  return out;
}

void write_models_info(const fs::path& path, const std::map<int, ModelInfo>& info) {
  ojson root = ojson::object();
  for (const auto& [id, m] : info) {
    ojson e = ojson::object();
    e[keys::kDiameter] = m.diameter;
    for (int a = 0; a < 3; ++a) {
      e[keys::kMin[a]] = m.min[a];
      e[keys::kSize[a]] = m.size[a];
    }
    root[std::to_string(id)] = e;
  }
  write_text_atomic(path, jr::dump_pretty(root));
}

std::vector<ObjectRecord> read_object_registry(const fs::path& path) {
  std::vector<ObjectRecord> out;
  if (!fs::exists(path)) return out;
  std::vector<std::string> warnings;
  const jr::Context ctx{path.string(), &warnings};
  const jr::json root = jr::parse_file(path);
  jr::expect_object(ctx, root, "", {"format", "objects"});
  const std::string format = jr::string(ctx, jr::require(ctx, root, "", "format", kObjectRegistryFormat), "format");
  if (format != kObjectRegistryFormat) jr::fail(ctx, "format", std::string("expected \"") + kObjectRegistryFormat + "\", got \"" + format + "\"");
  const jr::json& objects = jr::require(ctx, root, "", "objects", "a list of objects");
  if (!objects.is_array()) jr::fail(ctx, "objects", "expected a list of objects");
  std::set<int> ids;
  std::set<std::pair<std::string, std::string>> links;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string p = jr::join("objects", i);
    const jr::json& o = objects[i];
    jr::expect_object(ctx, o, p, {"obj_id", "mechanism", "link", "ply_bytes", "ply_fnv1a64"});
    ObjectRecord r;
    r.obj_id = jr::integer(ctx, jr::require(ctx, o, p, "obj_id", "an object id 1..999999"), jr::join(p, "obj_id"));
    if (r.obj_id < 1 || r.obj_id > 999999) jr::fail(ctx, jr::join(p, "obj_id"), "expected an object id 1..999999");
    r.mechanism = jr::string(ctx, jr::require(ctx, o, p, "mechanism", "the mechanism's name"), jr::join(p, "mechanism"));
    r.link = jr::string(ctx, jr::require(ctx, o, p, "link", "the link's name"), jr::join(p, "link"));
    const double bytes = jr::number(ctx, jr::require(ctx, o, p, "ply_bytes", "the model's size in bytes"), jr::join(p, "ply_bytes"));
    if (!(bytes >= 0.0) || bytes > 9e15 || bytes != static_cast<double>(static_cast<std::uintmax_t>(bytes)))
      jr::fail(ctx, jr::join(p, "ply_bytes"), "expected a byte count");
    r.ply_bytes = static_cast<std::uintmax_t>(bytes);
    r.ply_fnv1a64 = jr::string(ctx, jr::require(ctx, o, p, "ply_fnv1a64", "16 hex digits"), jr::join(p, "ply_fnv1a64"));
    if (!ids.insert(r.obj_id).second) jr::fail(ctx, jr::join(p, "obj_id"), "object id " + std::to_string(r.obj_id) + " is listed twice");
    if (!links.insert({r.mechanism, r.link}).second)
      jr::fail(ctx, p, "link '" + r.link + "' of mechanism '" + r.mechanism + "' is listed twice");
    out.push_back(std::move(r));
  }
  return out;
}

void write_object_registry(const fs::path& path, const std::vector<ObjectRecord>& objects) {
  ojson list = ojson::array();
  for (const ObjectRecord& r : objects) {
    ojson o = ojson::object();
    o["obj_id"] = r.obj_id;
    o["mechanism"] = r.mechanism;
    o["link"] = r.link;
    o["ply_bytes"] = r.ply_bytes;
    o["ply_fnv1a64"] = r.ply_fnv1a64;
    list.push_back(o);
  }
  ojson root = ojson::object();
  root["format"] = kObjectRegistryFormat;
  root["objects"] = list;
  write_text_atomic(path, jr::dump_pretty(root));
}

void write_camera_json(const fs::path& path, const PinholeCamera& camera, double depth_scale_mm) {
  ojson root = ojson::object();
  root["cx"] = camera.K(0, 2);
  root["cy"] = camera.K(1, 2);
  root[keys::kDepthScale] = depth_scale_mm;
  root["fx"] = camera.K(0, 0);
  root["fy"] = camera.K(1, 1);
  root["height"] = camera.height;
  root["width"] = camera.width;
  write_text_atomic(path, jr::dump_pretty(root));
}

void write_scene_files(const fs::path& scene_dir, const Scene& scene, const MechanismModel& model) {
  ojson cams = ojson::object(), gt = ojson::object(), info = ojson::object(), images = ojson::object();
  for (const SceneImage& im : scene.images) {
    const std::string key = std::to_string(im.image_id);
    ojson c = ojson::object();
    c[keys::kCamK] = row_major(im.camera.K);
    c[keys::kCamRw2c] = row_major(im.camera.T_cam_world.linear());
    c[keys::kCamTw2c] = mm(im.camera.T_cam_world.translation());
    c[keys::kDepthScale] = im.depth_scale_mm;
    cams[key] = c;
    ojson g = ojson::array(), n = ojson::array();
    for (const Instance& in : im.instances) {
      ojson e = ojson::object();
      e[keys::kCamRm2c] = row_major(in.T_cam_model.linear());
      e[keys::kCamTm2c] = mm(in.T_cam_model.translation());
      e[keys::kObjId] = in.obj_id;
      g.push_back(e);
      ojson f = ojson::object();
      f[keys::kBboxObj] = box(in.bbox_obj);
      f[keys::kBboxVisib] = box(in.bbox_visib);
      f[keys::kPxCountAll] = in.px_count_all;
      f[keys::kPxCountValid] = in.px_count_valid;
      f[keys::kPxCountVisib] = in.px_count_visib;
      f[keys::kVisibFract] = in.visib_fract;
      n.push_back(f);
    }
    gt[key] = g;
    info[key] = n;
    ojson j = ojson::object();
    j["frame"] = im.frame;
    j["joints"] = ojson::array();
    for (Eigen::Index q = 0; q < im.joints.size(); ++q) j["joints"].push_back(im.joints[q]);
    j["T_world_base"] = jr::to_row_major(im.T_world_base);
    j["constraint_deviation_m"] = im.constraint_deviation_m;
    images[key] = j;
  }
  ojson links = ojson::array();
  for (const SceneLink& l : scene.links) {
    ojson o = ojson::object();
    o["name"] = l.name;
    o["obj_id"] = l.obj_id >= 0 ? ojson(l.obj_id) : ojson(nullptr);
    o["gt_id"] = l.gt_id >= 0 ? ojson(l.gt_id) : ojson(nullptr);
    o["T_link_model"] = jr::to_row_major(l.T_link_model);
    links.push_back(o);
  }
  ojson joints = ojson::array();
  for (const Joint& jt : model.mechanism.joints) {
    ojson o = ojson::object();
    o["name"] = jt.name;
    o["type"] = jt.type == JointType::kPrismatic ? "prismatic" : "revolute";
    o["unit"] = jt.type == JointType::kPrismatic ? "m" : "rad";
    joints.push_back(o);
  }
  ojson root = ojson::object();
  root["format"] = kSceneJointsFormat;
  root["scene_id"] = scene.scene_id;
  root["camera"] = ojson::object({{"index", scene.camera_index}, {"name", scene.camera_name}});
  root["sequence"] = scene.sequence;
  root["joints"] = joints;
  root["links"] = links;
  root["mechanism"] = mechanism_to_json(model, scene_dir);
  root["images"] = images;
  write_text_atomic(scene_dir / keys::kSceneCamera, jr::dump_pretty(cams));
  write_text_atomic(scene_dir / keys::kSceneGt, jr::dump_pretty(gt));
  write_text_atomic(scene_dir / keys::kSceneGtInfo, jr::dump_pretty(info));
  write_text_atomic(scene_dir / keys::kSceneJoints, jr::dump_pretty(root));
}

}  // namespace lct::bop
