#include "scenarios/state_io.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/constraints.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"

namespace lct {
namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;
namespace jr = json_read;

std::vector<std::string> names(const jr::Context& ctx, const json& root, const std::string& key) {
  const json& a = jr::require(ctx, root, "", key, "an array of names");
  if (!a.is_array()) jr::fail(ctx, key, "expected an array of names");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back(jr::string(ctx, a[i], jr::join(key, i)));
  return out;
}

ojson number_json(double v) {
  if (std::isnan(v)) return ojson(nullptr);
  // Integral values (counts) are written as integers; both read back equal.
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9007199254740992.0) return ojson(static_cast<long long>(v));
  return ojson(v);
}

}  // namespace

std::optional<std::string> FrameExtras::text(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end() || !std::holds_alternative<std::string>(it->second)) return std::nullopt;
  return std::get<std::string>(it->second);
}

std::optional<double> FrameExtras::number(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end() || !std::holds_alternative<double>(it->second)) return std::nullopt;
  return std::get<double>(it->second);
}

std::optional<bool> FrameExtras::flag(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end() || !std::holds_alternative<bool>(it->second)) return std::nullopt;
  return std::get<bool>(it->second);
}

std::optional<std::vector<double>> FrameExtras::array(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end() || !std::holds_alternative<std::vector<double>>(it->second)) return std::nullopt;
  return std::get<std::vector<double>>(it->second);
}

StateFile make_state_file(const Mechanism& mechanism) {
  StateFile f;
  f.mechanism = mechanism.name;
  for (const Joint& j : mechanism.joints) f.joints.push_back(j.name);
  for (const Link& l : mechanism.links) f.links.push_back(l.name);
  return f;
}

StateFrame make_state_frame(const Mechanism& mechanism, const State& state, int index) {
  ChainData data = make_chain_data(mechanism);
  forward_kinematics(mechanism, state, data);
  StateFrame frame;
  frame.index = index;
  frame.T_world_base = state.T_world_base;
  frame.joints = state.theta;
  frame.T_world_link = data.T_world_link;
  frame.constraint_deviation_m = constraint_deviation(mechanism, data);
  return frame;
}

State to_state(const StateFrame& frame) {
  State s;
  s.T_world_base = frame.T_world_base;
  s.theta = frame.joints;
  return s;
}

StateFile read_state_file(const std::filesystem::path& path) {
  const json root = jr::parse_file(path);
  const jr::Context ctx{path.string(), nullptr};
  if (!root.is_object()) jr::fail(ctx, "", "expected a state object");
  const std::string fmt = jr::string(ctx, jr::require(ctx, root, "", "format", std::string("\"") + kStateFormat + "\""), "format");
  if (fmt != kStateFormat) jr::fail(ctx, "format", std::string("expected \"") + kStateFormat + "\", got \"" + fmt + "\"");
  StateFile f;
  f.mechanism = jr::string(ctx, jr::require(ctx, root, "", "mechanism", "the mechanism's name"), "mechanism");
  f.joints = names(ctx, root, "joints");
  f.links = names(ctx, root, "links");
  if (f.links.empty()) jr::fail(ctx, "links", "expected at least the base link");
  if (const json* p = jr::optional(root, "profile")) f.profile = jr::string(ctx, *p, "profile");
  const json& frames = jr::require(ctx, root, "", "frames", "an array of frames");
  if (!frames.is_array()) jr::fail(ctx, "frames", "expected an array of frames");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string fp = jr::join("frames", i);
    const json& fj = frames[i];
    if (!fj.is_object()) jr::fail(ctx, fp, "expected a frame object");
    StateFrame frame;
    frame.index = jr::integer(ctx, jr::require(ctx, fj, fp, "index", "the frame index"), jr::join(fp, "index"));
    if (frame.index < 0) jr::fail(ctx, jr::join(fp, "index"), "expected an index >= 0");
    frame.T_world_base = jr::rigid_row_major(ctx, jr::require(ctx, fj, fp, "T_world_base", "16 numbers, row-major"), jr::join(fp, "T_world_base"));
    const std::vector<double> q = jr::numbers(ctx, jr::require(ctx, fj, fp, "joints", "one value per joint"), jr::join(fp, "joints"),
                                              static_cast<int>(f.joints.size()));
    frame.joints = Eigen::Map<const VecX>(q.data(), static_cast<Eigen::Index>(q.size()));
    const std::string lp = jr::join(fp, "T_world_link");
    const json& lj = jr::require(ctx, fj, fp, "T_world_link", "an object {link name: 16 numbers}");
    if (!lj.is_object()) jr::fail(ctx, lp, "expected an object {link name: 16 numbers}");
    for (const std::string& name : f.links) {
      frame.T_world_link.push_back(jr::rigid_row_major(ctx, jr::require(ctx, lj, lp, name, "16 numbers, row-major"), jr::join(lp, name)));
    }
    if (lj.size() != f.links.size()) jr::fail(ctx, lp, "expected exactly the links of \"links\" (" + std::to_string(f.links.size()) + ")");
    frame.constraint_deviation_m = jr::number(ctx, jr::require(ctx, fj, fp, "constraint_deviation_m", "metres"), jr::join(fp, "constraint_deviation_m"));
    for (auto it = fj.begin(); it != fj.end(); ++it) {
      const std::string& key = it.key();
      if (key == "index" || key == "T_world_base" || key == "joints" || key == "T_world_link" || key == "constraint_deviation_m") continue;
      const std::string kp = jr::join(fp, key);
      // Extras may hold NaN (e.g. no correspondences), written as null.
      const auto extra_number = [&](const json& v, const std::string& p) {
        return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : jr::number(ctx, v, p);
      };
      if (it->is_boolean()) {
        frame.extras.set(key, it->get<bool>());
      } else if (it->is_string()) {
        frame.extras.set(key, it->get<std::string>());
      } else if (it->is_number() || it->is_null()) {
        frame.extras.set(key, extra_number(*it, kp));
      } else if (it->is_array()) {
        std::vector<double> values;
        for (std::size_t e = 0; e < it->size(); ++e) values.push_back(extra_number((*it)[e], jr::join(kp, e)));
        frame.extras.set(key, std::move(values));
      } else {
        jr::fail(ctx, kp, "expected a number (null for NaN), a boolean, a string or an array of numbers");
      }
    }
    f.frames.push_back(std::move(frame));
  }
  return f;
}

bool InitialState::complete() const {
  return std::all_of(known.begin(), known.end(), [](bool k) { return k; });
}

State InitialState::state() const {
  State s;
  s.T_world_base = T_world_base;
  s.theta = joints;
  return s;
}

InitialState read_initial_state(const std::filesystem::path& path, const Mechanism& m) {
  const json root = jr::parse_file(path);
  const jr::Context ctx{path.string(), nullptr};
  if (!root.is_object()) jr::fail(ctx, "", std::string("expected an object (\"") + kStateFormat + "\" or \"" + kInitFormat + "\")");
  const std::string fmt = jr::string(ctx, jr::require(ctx, root, "", "format", std::string("\"") + kStateFormat + "\" or \"" + kInitFormat + "\""), "format");
  InitialState init;
  init.joints = VecX::Zero(m.num_joints());
  init.known.assign(m.num_joints(), false);
  if (fmt == kStateFormat) {
    const StateFile file = read_state_file(path);
    if (file.mechanism != m.name) jr::fail(ctx, "mechanism", "expected '" + m.name + "' (the model's), got '" + file.mechanism + "'");
    if (file.frames.empty()) jr::fail(ctx, "frames", "expected the frame-0 state, found none");
    if (static_cast<int>(file.joints.size()) != m.num_joints())
      jr::fail(ctx, "joints", "expected the " + std::to_string(m.num_joints()) + " joints of mechanism '" + m.name +
                                  "', got " + std::to_string(file.joints.size()));
    for (int j = 0; j < m.num_joints(); ++j)
      if (file.joints[j] != m.joints[j].name)
        jr::fail(ctx, jr::join("joints", j), "expected '" + m.joints[j].name + "', got '" + file.joints[j] + "'");
    init.T_world_base = file.frames[0].T_world_base;
    init.joints = file.frames[0].joints;
    init.known.assign(m.num_joints(), true);
    return init;
  }
  if (fmt != kInitFormat)
    jr::fail(ctx, "format", std::string("expected \"") + kStateFormat + "\" or \"" + kInitFormat + "\", got \"" + fmt + "\"");
  for (auto it = root.begin(); it != root.end(); ++it)
    if (it.key() != "format" && it.key() != "mechanism" && it.key() != "base" && it.key() != "joints_deg" &&
        it.key() != "joints_mm")
      jr::fail(ctx, it.key(), "unknown key (expected format, mechanism, base, joints_deg, joints_mm)");
  if (const json* name = jr::optional(root, "mechanism")) {
    const std::string n = jr::string(ctx, *name, "mechanism");
    if (n != m.name) jr::fail(ctx, "mechanism", "expected '" + m.name + "' (the model's), got '" + n + "'");
  }
  const json& base = jr::require(ctx, root, "", "base", "the base pose ({\"position_m\", \"rpy_deg\"} or {\"matrix\"})");
  if (!base.is_object()) jr::fail(ctx, "base", "expected a pose object ({\"position_m\", \"rpy_deg\"} or {\"matrix\"})");
  for (auto it = base.begin(); it != base.end(); ++it)
    if (it.key() != "position_m" && it.key() != "rpy_deg" && it.key() != "matrix")
      jr::fail(ctx, jr::join("base", it.key()), "unknown key (expected position_m and rpy_deg, or matrix)");
  if (!jr::optional(base, "position_m") && !jr::optional(base, "matrix"))
    jr::fail(ctx, "base", "expected \"position_m\" (with \"rpy_deg\") or \"matrix\"");
  init.T_world_base = jr::pose(ctx, base, "base");
  const auto joints = [&](const char* key, JointType type, double to_si) {
    const json* obj = jr::optional(root, key);
    if (!obj) return;
    if (!obj->is_object()) jr::fail(ctx, key, "expected an object {joint name: value}");
    for (auto it = obj->begin(); it != obj->end(); ++it) {
      const std::string p = jr::join(key, it.key());
      int j = 0;
      while (j < m.num_joints() && m.joints[j].name != it.key()) ++j;
      if (j == m.num_joints()) jr::fail(ctx, p, "no joint of that name in mechanism '" + m.name + "'");
      if (m.joints[j].type != type)
        jr::fail(ctx, p, std::string("is a ") + (type == JointType::kRevolute ? "prismatic joint: give it in joints_mm"
                                                                               : "revolute joint: give it in joints_deg"));
      init.joints[j] = jr::number(ctx, it.value(), p) * to_si;
      init.known[j] = true;
    }
  };
  joints("joints_deg", JointType::kRevolute, M_PI / 180.0);
  joints("joints_mm", JointType::kPrismatic, 1e-3);
  return init;
}

void write_state_file(const StateFile& f, const std::filesystem::path& path) {
  ojson root;
  root["format"] = kStateFormat;
  root["mechanism"] = f.mechanism;
  root["joints"] = f.joints;
  root["links"] = f.links;
  if (!f.profile.empty()) root["profile"] = f.profile;
  ojson frames = ojson::array();
  for (const StateFrame& fr : f.frames) {
    if (fr.joints.size() != static_cast<Eigen::Index>(f.joints.size()) || fr.T_world_link.size() != f.links.size()) {
      throw InputError("write_state_file(" + path.string() + "): frame " + std::to_string(fr.index) + ": expected " +
                       std::to_string(f.joints.size()) + " joint values and " + std::to_string(f.links.size()) + " link poses");
    }
    ojson fj;
    fj["index"] = fr.index;
    fj["T_world_base"] = jr::to_row_major(fr.T_world_base);
    fj["joints"] = std::vector<double>(fr.joints.data(), fr.joints.data() + fr.joints.size());
    ojson links = ojson::object();
    for (std::size_t k = 0; k < f.links.size(); ++k) links[f.links[k]] = jr::to_row_major(fr.T_world_link[k]);
    fj["T_world_link"] = links;
    fj["constraint_deviation_m"] = fr.constraint_deviation_m;
    for (const auto& [key, value] : fr.extras.values()) {
      if (std::holds_alternative<double>(value)) {
        fj[key] = number_json(std::get<double>(value));
      } else if (std::holds_alternative<bool>(value)) {
        fj[key] = std::get<bool>(value);
      } else if (std::holds_alternative<std::string>(value)) {
        fj[key] = std::get<std::string>(value);
      } else {
        ojson a = ojson::array();
        for (double v : std::get<std::vector<double>>(value)) a.push_back(number_json(v));
        fj[key] = a;
      }
    }
    frames.push_back(fj);
  }
  root["frames"] = frames;
  write_text_atomic(path, jr::dump_pretty(root));
}

}  // namespace lct
