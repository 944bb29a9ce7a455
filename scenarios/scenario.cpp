#include "scenarios/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"
#include "scenarios/mechanism_json.hpp"

namespace lct {
namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;
namespace jr = json_read;
constexpr double kDeg = M_PI / 180.0;

/// A limit as text ("128", "0.5").
std::string number_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Key suffix and scale (display unit → internal) of a joint's values.
struct JointUnit {
  const char* suffix;
  double scale;
};
JointUnit unit_of(const Joint& joint) {
  return joint.type == JointType::kRevolute ? JointUnit{"_deg", kDeg} : JointUnit{"_mm", 1e-3};
}

DrivingLaw parse_driving(const jr::Context& ctx, const json& j, const std::string& path, const Mechanism& mech) {
  if (!j.is_object()) jr::fail(ctx, path, "expected a driving-law object");
  DrivingLaw law;
  const std::string name = jr::string(ctx, jr::require(ctx, j, path, "joint", "the name of a driving joint"), jr::join(path, "joint"));
  law.joint = -1;
  for (int k = 0; k < mech.num_joints(); ++k)
    if (mech.joints[static_cast<std::size_t>(k)].name == name) law.joint = k;
  if (law.joint < 0) jr::fail(ctx, jr::join(path, "joint"), "unknown joint '" + name + "'");
  const JointUnit u = unit_of(mech.joints[static_cast<std::size_t>(law.joint)]);
  const std::string s = u.suffix;
  const std::string type = jr::string(ctx, jr::require(ctx, j, path, "law", "\"constant_speed\", \"sinusoid\" or \"keyframes\""), jr::join(path, "law"));
  const auto key = [&](const std::string& base) { return base + s; };
  if (type == "constant_speed") {
    jr::expect_object(ctx, j, path, {"joint", "law", key("start").c_str(), ("speed" + s + "_per_frame").c_str(), "hold_from_frame"});
    law.type = DrivingLaw::Type::kConstantSpeed;
    law.start = jr::number_or(ctx, j, path, key("start"), 0.0) * u.scale;
    law.speed_per_frame = jr::number(ctx, jr::require(ctx, j, path, "speed" + s + "_per_frame", "the speed per frame"), jr::join(path, "speed" + s + "_per_frame")) * u.scale;
  } else if (type == "sinusoid") {
    jr::expect_object(ctx, j, path, {"joint", "law", key("center").c_str(), key("amplitude").c_str(), "period_frames", "phase_deg", "hold_from_frame"});
    law.type = DrivingLaw::Type::kSinusoid;
    law.center = jr::number(ctx, jr::require(ctx, j, path, key("center"), "the centre value"), jr::join(path, key("center"))) * u.scale;
    law.amplitude = jr::number(ctx, jr::require(ctx, j, path, key("amplitude"), "the amplitude"), jr::join(path, key("amplitude"))) * u.scale;
    law.period_frames = jr::number(ctx, jr::require(ctx, j, path, "period_frames", "the period in frames (> 0)"), jr::join(path, "period_frames"));
    if (!(law.period_frames > 0)) jr::fail(ctx, jr::join(path, "period_frames"), "expected a period > 0 frames");
    law.phase = jr::number_or(ctx, j, path, "phase_deg", 0.0) * kDeg;
  } else if (type == "keyframes") {
    jr::expect_object(ctx, j, path, {"joint", "law", ("keyframes" + s).c_str(), "hold_from_frame"});
    law.type = DrivingLaw::Type::kKeyframes;
    const std::string kp = jr::join(path, "keyframes" + s);
    const json& kf = jr::require(ctx, j, path, "keyframes" + s, "an array of [frame, value] pairs");
    if (!kf.is_array() || kf.empty()) jr::fail(ctx, kp, "expected a non-empty array of [frame, value] pairs");
    for (std::size_t i = 0; i < kf.size(); ++i) {
      const std::vector<double> fv = jr::numbers(ctx, kf[i], jr::join(kp, i), 2);
      if (!law.keyframes.empty() && fv[0] <= law.keyframes.back().first) jr::fail(ctx, jr::join(kp, i), "expected increasing frames");
      law.keyframes.emplace_back(fv[0], fv[1] * u.scale);
    }
  } else {
    jr::fail(ctx, jr::join(path, "law"), "expected \"constant_speed\", \"sinusoid\" or \"keyframes\", got \"" + type + "\"");
  }
  law.hold_from_frame = jr::integer_or(ctx, j, path, "hold_from_frame", -1);
  return law;
}

ojson driving_to_json(const DrivingLaw& law, const Mechanism& mech) {
  const Joint& joint = mech.joints[static_cast<std::size_t>(law.joint)];
  const JointUnit u = unit_of(joint);
  const std::string s = u.suffix;
  ojson j;
  j["joint"] = joint.name;
  switch (law.type) {
    case DrivingLaw::Type::kConstantSpeed:
      j["law"] = "constant_speed";
      j["start" + s] = law.start / u.scale;
      j["speed" + s + "_per_frame"] = law.speed_per_frame / u.scale;
      break;
    case DrivingLaw::Type::kSinusoid:
      j["law"] = "sinusoid";
      j["center" + s] = law.center / u.scale;
      j["amplitude" + s] = law.amplitude / u.scale;
      j["period_frames"] = law.period_frames;
      j["phase_deg"] = law.phase / kDeg;
      break;
    case DrivingLaw::Type::kKeyframes: {
      j["law"] = "keyframes";
      ojson kf = ojson::array();
      for (const auto& [f, v] : law.keyframes) kf.push_back(ojson::array({f, v / u.scale}));
      j["keyframes" + s] = kf;
      break;
    }
  }
  if (law.hold_from_frame >= 0) j["hold_from_frame"] = law.hold_from_frame;
  return j;
}

MotionLaw parse_motion(const jr::Context& ctx, const json& j, const std::string& path, const MechanismModel& model) {
  jr::expect_object(ctx, j, path, {"frames", "fps", "driving", "base"});
  MotionLaw motion;
  motion.frames = jr::integer(ctx, jr::require(ctx, j, path, "frames", "the number of frames (>= 1)"), jr::join(path, "frames"));
  if (motion.frames < 1 || motion.frames > limits::kMaxFrames) {
    jr::fail(ctx, jr::join(path, "frames"), "expected 1.." + std::to_string(limits::kMaxFrames) + " frames, got " + std::to_string(motion.frames));
  }
  motion.fps = jr::number_or(ctx, j, path, "fps", 25.0);
  if (!(motion.fps > 0)) jr::fail(ctx, jr::join(path, "fps"), "expected fps > 0");
  const auto& driving = model.assembly.driving_joints;
  motion.driving.resize(driving.size());
  std::vector<bool> given(driving.size(), false);
  if (const json* dj = jr::optional(j, "driving")) {
    const std::string dp = jr::join(path, "driving");
    if (!dj->is_array()) jr::fail(ctx, dp, "expected an array of driving laws");
    for (std::size_t i = 0; i < dj->size(); ++i) {
      const DrivingLaw law = parse_driving(ctx, (*dj)[i], jr::join(dp, i), model.mechanism);
      const auto it = std::find(driving.begin(), driving.end(), law.joint);
      if (it == driving.end()) {
        jr::fail(ctx, jr::join(jr::join(dp, i), "joint"), "joint '" + model.mechanism.joints[static_cast<std::size_t>(law.joint)].name +
                                                              "' is not a driving joint of the mechanism (assembly.driving_joints)");
      }
      const auto d = static_cast<std::size_t>(it - driving.begin());
      if (given[d]) jr::fail(ctx, jr::join(jr::join(dp, i), "joint"), "a second law for the same joint");
      given[d] = true;
      motion.driving[d] = law;
    }
  }
  for (std::size_t d = 0; d < driving.size(); ++d) {
    if (!given[d]) {
      jr::fail(ctx, jr::join(path, "driving"), "missing a law for the driving joint '" +
                                                   model.mechanism.joints[static_cast<std::size_t>(driving[d])].name + "'");
    }
  }
  if (const json* bj = jr::optional(j, "base")) {
    const std::string bp = jr::join(path, "base");
    jr::expect_object(ctx, *bj, bp, {"pose", "keyframes"});
    motion.base_keyframes.clear();
    if (const json* p = jr::optional(*bj, "pose")) motion.base_keyframes.push_back({0.0, jr::pose(ctx, *p, jr::join(bp, "pose"))});
    if (const json* kf = jr::optional(*bj, "keyframes")) {
      if (!motion.base_keyframes.empty()) jr::fail(ctx, bp, "expected either \"pose\" or \"keyframes\", not both");
      const std::string kp = jr::join(bp, "keyframes");
      if (!kf->is_array() || kf->empty()) jr::fail(ctx, kp, "expected a non-empty array of {\"frame\", \"pose\"}");
      for (std::size_t i = 0; i < kf->size(); ++i) {
        const std::string ip = jr::join(kp, i);
        jr::expect_object(ctx, (*kf)[i], ip, {"frame", "pose"});
        BaseKeyframe key;
        key.frame = jr::number(ctx, jr::require(ctx, (*kf)[i], ip, "frame", "a frame number"), jr::join(ip, "frame"));
        key.T_world_base = jr::pose(ctx, jr::require(ctx, (*kf)[i], ip, "pose", "a pose"), jr::join(ip, "pose"));
        if (!motion.base_keyframes.empty() && key.frame <= motion.base_keyframes.back().frame) {
          jr::fail(ctx, jr::join(ip, "frame"), "expected increasing frames");
        }
        motion.base_keyframes.push_back(key);
      }
    }
    if (motion.base_keyframes.empty()) jr::fail(ctx, bp, "expected \"pose\" or \"keyframes\"");
  }
  return motion;
}

/// The optional number `key` of `obj` (`fallback` when absent) in [lo, hi],
/// or (lo, hi] when lo_open (hi infinite: no upper bound); else an error
/// naming the range and `what`.
double number_in(const jr::Context& ctx, const json& obj, const std::string& path, const std::string& key, double fallback,
                 double lo, bool lo_open, double hi, const std::string& what) {
  const double v = jr::number_or(ctx, obj, path, key, fallback);
  if ((lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
    const std::string range = std::isinf(hi) ? std::string(lo_open ? "> " : ">= ") + number_text(lo)
                                              : std::string("in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
    jr::fail(ctx, jr::join(path, key), "expected " + what + " " + range + ", got " + number_text(v));
  }
  return v;
}

DepthNoise parse_depth_noise(const jr::Context& ctx, const json& j, const std::string& path) {
  jr::expect_object(ctx, j, path, {"enabled", "sigma_mm", "reference_z_m", "edge_px", "edge_jump_mm", "grazing_deg", "dropout"});
  const DepthNoise d;
  DepthNoise noise;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  noise.enabled = jr::boolean_or(ctx, j, path, "enabled", true);
  noise.sigma_mm = number_in(ctx, j, path, "sigma_mm", d.sigma_mm, 0.0, false, kInf, "a sigma in mm");
  noise.reference_z_m = number_in(ctx, j, path, "reference_z_m", d.reference_z_m, 0.0, true, kInf, "a depth in m");
  noise.edge_px = jr::integer_or(ctx, j, path, "edge_px", d.edge_px);
  if (noise.edge_px < 0 || noise.edge_px > limits::kMaxImageSide) {
    jr::fail(ctx, jr::join(path, "edge_px"), "expected a width in 0.." + std::to_string(limits::kMaxImageSide) + " pixels, got " +
                                                 std::to_string(noise.edge_px));
  }
  noise.edge_jump_mm = number_in(ctx, j, path, "edge_jump_mm", d.edge_jump_mm, 0.0, true, kInf, "a depth step in mm");
  noise.grazing_deg = number_in(ctx, j, path, "grazing_deg", d.grazing_deg, 0.0, true, 90.0, "an angle in degrees");
  noise.dropout = number_in(ctx, j, path, "dropout", d.dropout, 0.0, false, 1.0, "a fraction");
  return noise;
}

/// A camera's "depth" object; its presence enables depth unless "enabled": false.
DepthSpec parse_depth(const jr::Context& ctx, const json& j, const std::string& path) {
  jr::expect_object(ctx, j, path, {"enabled", "scale_mm", "noise"});
  DepthSpec depth;
  depth.enabled = jr::boolean_or(ctx, j, path, "enabled", true);
  depth.scale_mm = number_in(ctx, j, path, "scale_mm", depth.scale_mm, 0.0, true, limits::kMaxDepthScaleMm, "millimetres per unit");
  if (const json* n = jr::optional(j, "noise")) depth.noise = parse_depth_noise(ctx, *n, jr::join(path, "noise"));
  return depth;
}

ojson depth_to_json(const DepthSpec& d) {
  ojson noise;
  noise["enabled"] = d.noise.enabled;
  noise["sigma_mm"] = d.noise.sigma_mm;
  noise["reference_z_m"] = d.noise.reference_z_m;
  noise["edge_px"] = d.noise.edge_px;
  noise["edge_jump_mm"] = d.noise.edge_jump_mm;
  noise["grazing_deg"] = d.noise.grazing_deg;
  noise["dropout"] = d.noise.dropout;
  ojson j;
  j["enabled"] = d.enabled;
  j["scale_mm"] = d.scale_mm;
  j["noise"] = noise;
  return j;
}

CameraSpec parse_camera(const jr::Context& ctx, const json& j, const std::string& path) {
  jr::expect_object(ctx, j, path, {"name", "image_size", "fx", "fy", "cx", "cy", "distortion", "T_cam_world", "look_at", "depth"});
  CameraSpec cam;
  cam.name = jr::string_or(ctx, j, path, "name", "");
  const std::vector<double> size = jr::numbers(ctx, jr::require(ctx, j, path, "image_size", "[width, height] in pixels"), jr::join(path, "image_size"), 2);
  // Checked before the conversion to int: out of range it is undefined.
  for (double side : size) {
    if (side < limits::kMinImageSide || side > limits::kMaxImageSide || side != std::floor(side)) {
      std::ostringstream got;
      got << "[" << size[0] << ", " << size[1] << "]";
      jr::fail(ctx, jr::join(path, "image_size"), "expected integer [width, height] in " + std::to_string(limits::kMinImageSide) + ".." +
                                                      std::to_string(limits::kMaxImageSide) +
                                                      " pixels, got " + got.str());
    }
  }
  cam.camera.width = static_cast<int>(size[0]);
  cam.camera.height = static_cast<int>(size[1]);
  const auto positive = [&](const char* key) {
    const double v = jr::number(ctx, jr::require(ctx, j, path, key, "pixels"), jr::join(path, key));
    if (!(v > 0)) jr::fail(ctx, jr::join(path, key), "expected a focal length > 0 pixels");
    return v;
  };
  cam.camera.K = Mat3::Identity();
  cam.camera.K(0, 0) = positive("fx");
  cam.camera.K(1, 1) = positive("fy");
  cam.camera.K(0, 2) = jr::number(ctx, jr::require(ctx, j, path, "cx", "pixels"), jr::join(path, "cx"));
  cam.camera.K(1, 2) = jr::number(ctx, jr::require(ctx, j, path, "cy", "pixels"), jr::join(path, "cy"));
  if (const json* d = jr::optional(j, "distortion")) {
    cam.distortion = jr::numbers(ctx, *d, jr::join(path, "distortion"));
    const std::size_t n = cam.distortion.size();
    if (n != 0 && !is_opencv_distortion_size(n)) {
      jr::fail(ctx, jr::join(path, "distortion"), "expected 0, 4, 5, 8, 12 or 14 OpenCV coefficients, got " + std::to_string(n));
    }
    const LensCheck lens = check_lens_distortion(cam.distortion, cam.camera.K, cam.camera.width, cam.camera.height);
    if (!lens.error.empty()) jr::fail(ctx, jr::join(path, "distortion"), lens.error);
    if (!lens.warning.empty() && ctx.warnings) ctx.warnings->push_back(ctx.file + ": " + jr::join(path, "distortion") + ": " + lens.warning);
  }
  const json* T = jr::optional(j, "T_cam_world");
  const json* la = jr::optional(j, "look_at");
  if ((T != nullptr) == (la != nullptr)) jr::fail(ctx, path, "expected exactly one of \"T_cam_world\" (16 numbers, row-major) or \"look_at\"");
  if (T) {
    cam.camera.T_cam_world = jr::rigid_row_major(ctx, *T, jr::join(path, "T_cam_world"));
  } else {
    const std::string lp = jr::join(path, "look_at");
    jr::expect_object(ctx, *la, lp, {"eye_m", "target_m", "up"});
    const Vec3 eye = jr::vec3(ctx, jr::require(ctx, *la, lp, "eye_m", "the camera centre in metres"), jr::join(lp, "eye_m"));
    const Vec3 target = jr::vec3(ctx, jr::require(ctx, *la, lp, "target_m", "the looked-at point in metres"), jr::join(lp, "target_m"));
    const Vec3 up = jr::direction(ctx, jr::require(ctx, *la, lp, "up", "a non-zero up direction"), jr::join(lp, "up"));
    try {
      cam.camera.T_cam_world = look_at_T_cam_world(eye, target, up);
    } catch (const InputError& e) {
      jr::fail(ctx, lp, e.what());
    }
  }
  if (const json* d = jr::optional(j, "depth")) cam.depth = parse_depth(ctx, *d, jr::join(path, "depth"));
  return cam;
}

SceneSpec parse_scene(const jr::Context& ctx, const json& j, const std::string& path) {
  jr::expect_object(ctx, j, path, {"background", "background_color", "distractors", "occluder", "lights", "ambient", "noise_sigma_8bit", "blur_sigma_px", "seed"});
  SceneSpec scene;
  const std::string bg = jr::string_or(ctx, j, path, "background", "plain");
  const std::optional<Background> background = background_from_name(bg);
  if (!background) jr::fail(ctx, jr::join(path, "background"), "expected \"plain\" or \"clutter\", got \"" + bg + "\"");
  scene.background = *background;
  if (const json* c = jr::optional(j, "background_color")) {
    const std::vector<double> rgb = jr::numbers(ctx, *c, jr::join(path, "background_color"), 3);
    for (double v : rgb)
      if (v < 0 || v > 1) jr::fail(ctx, jr::join(path, "background_color"), "expected linear RGB in [0, 1]");
    scene.background_color = Eigen::Vector3f(static_cast<float>(rgb[0]), static_cast<float>(rgb[1]), static_cast<float>(rgb[2]));
  }
  scene.distractors = jr::integer_or(ctx, j, path, "distractors", 0);
  if (scene.distractors < 0 || scene.distractors > limits::kMaxDistractors) {
    jr::fail(ctx, jr::join(path, "distractors"), "expected a count in 0.." + std::to_string(limits::kMaxDistractors) + ", got " +
                                                     std::to_string(scene.distractors));
  }
  if (const json* o = jr::optional(j, "occluder")) {
    const std::string op = jr::join(path, "occluder");
    jr::expect_object(ctx, *o, op, {"enabled", "kind", "start_frame", "end_frame"});
    scene.occluder.enabled = jr::boolean_or(ctx, *o, op, "enabled", true);
    scene.occluder.kind = jr::string_or(ctx, *o, op, "kind", "hand");
    if (scene.occluder.kind != "hand" && scene.occluder.kind != "box") jr::fail(ctx, jr::join(op, "kind"), "expected \"hand\" or \"box\"");
    scene.occluder.start_frame = jr::integer_or(ctx, *o, op, "start_frame", 0);
    scene.occluder.end_frame = jr::integer_or(ctx, *o, op, "end_frame", -1);
    if (scene.occluder.start_frame < 0) jr::fail(ctx, jr::join(op, "start_frame"), "expected a frame >= 0");
    if (scene.occluder.end_frame >= 0 && scene.occluder.end_frame < scene.occluder.start_frame) {
      jr::fail(ctx, jr::join(op, "end_frame"), "expected end_frame >= start_frame (or -1 for the last frame)");
    }
  }
  if (const json* l = jr::optional(j, "lights")) {
    const std::string lp = jr::join(path, "lights");
    if (!l->is_array()) jr::fail(ctx, lp, "expected an array of lights");
    for (std::size_t i = 0; i < l->size(); ++i) {
      const std::string ip = jr::join(lp, i);
      jr::expect_object(ctx, (*l)[i], ip, {"direction", "intensity"});
      LightSpec light;
      light.direction_world = jr::direction(ctx, jr::require(ctx, (*l)[i], ip, "direction", "a non-zero direction"), jr::join(ip, "direction"));
      light.intensity = jr::number_or(ctx, (*l)[i], ip, "intensity", 1.0);
      if (light.intensity < 0) jr::fail(ctx, jr::join(ip, "intensity"), "expected an intensity >= 0");
      scene.lights.push_back(light);
    }
  }
  scene.ambient = jr::number_or(ctx, j, path, "ambient", 0.3);
  if (scene.ambient < 0) jr::fail(ctx, jr::join(path, "ambient"), "expected ambient >= 0");
  scene.noise_sigma = jr::number_or(ctx, j, path, "noise_sigma_8bit", 0.0);
  if (scene.noise_sigma < 0 || scene.noise_sigma > limits::kMaxNoiseSigma8bit) {
    jr::fail(ctx, jr::join(path, "noise_sigma_8bit"), "expected a sigma in grey levels in [0, " + number_text(limits::kMaxNoiseSigma8bit) + "]");
  }
  scene.blur_sigma_px = jr::number_or(ctx, j, path, "blur_sigma_px", 0.0);
  if (scene.blur_sigma_px < 0 || scene.blur_sigma_px > limits::kMaxBlurSigmaPx) {
    jr::fail(ctx, jr::join(path, "blur_sigma_px"), "expected a sigma in pixels in [0, " + number_text(limits::kMaxBlurSigmaPx) + "]");
  }
  if (const json* s = jr::optional(j, "seed")) {
    if (!s->is_number_unsigned() && !(s->is_number_integer() && s->get<long long>() >= 0)) {
      jr::fail(ctx, jr::join(path, "seed"), "expected a non-negative integer");
    }
    scene.seed = s->get<std::uint64_t>();
  }
  return scene;
}

GateThresholds parse_gates(const jr::Context& ctx, const json& j, const std::string& path) {
  jr::expect_object(ctx, j, path, {"joint_angle_rms_deg", "joint_angle_max_deg", "joint_offset_rms_mm", "base_translation_rms_mm",
                                   "base_rotation_rms_deg", "constraint_deviation_mean_mm",
                                   "soft_hard_max_deg", "off_soft_ratio_min", "ground_plane_mean_mm", "max_lost_frames",
                                   "min_recovered", "tracked_joint_angle_rms_deg", "lost_flag_recall_min",
                                   "lost_flag_false_alarm_max"});
  GateThresholds g;
  const auto opt = [&](const char* key, std::optional<double>& out) {
    if (const json* v = jr::optional(j, key)) {
      out = jr::number(ctx, *v, jr::join(path, key));
      if (*out < 0) jr::fail(ctx, jr::join(path, key), "expected a threshold >= 0");
    }
  };
  opt("joint_angle_rms_deg", g.joint_angle_rms_deg);
  opt("joint_angle_max_deg", g.joint_angle_max_deg);
  opt("joint_offset_rms_mm", g.joint_offset_rms_mm);
  opt("base_translation_rms_mm", g.base_translation_rms_mm);
  opt("base_rotation_rms_deg", g.base_rotation_rms_deg);
  opt("constraint_deviation_mean_mm", g.constraint_deviation_mean_mm);
  opt("soft_hard_max_deg", g.soft_hard_max_deg);
  opt("off_soft_ratio_min", g.off_soft_ratio_min);
  opt("ground_plane_mean_mm", g.ground_plane_mean_mm);
  opt("tracked_joint_angle_rms_deg", g.tracked_joint_angle_rms_deg);
  opt("lost_flag_recall_min", g.lost_flag_recall_min);
  opt("lost_flag_false_alarm_max", g.lost_flag_false_alarm_max);
  for (const auto& [key, value] : {std::pair{"lost_flag_recall_min", g.lost_flag_recall_min},
                                   std::pair{"lost_flag_false_alarm_max", g.lost_flag_false_alarm_max}})
    if (value && *value > 1.0) jr::fail(ctx, jr::join(path, key), "expected a fraction in [0, 1]");
  for (const auto& [key, out] : {std::pair<const char*, std::optional<int>*>{"max_lost_frames", &g.max_lost_frames},
                                  std::pair<const char*, std::optional<int>*>{"min_recovered", &g.min_recovered}}) {
    if (const json* v = jr::optional(j, key)) {
      *out = jr::integer(ctx, *v, jr::join(path, key));
      if (**out < 0) jr::fail(ctx, jr::join(path, key), "expected a count >= 0");
    }
  }
  return g;
}

}  // namespace

double DrivingLaw::value_at(int frame) const {
  const double f = (hold_from_frame >= 0 && frame > hold_from_frame) ? hold_from_frame : frame;
  switch (type) {
    case Type::kConstantSpeed: return start + speed_per_frame * f;
    case Type::kSinusoid: return center + amplitude * std::sin(2.0 * M_PI * f / period_frames + phase);
    case Type::kKeyframes: {
      if (keyframes.empty()) return 0.0;
      if (f <= keyframes.front().first) return keyframes.front().second;
      for (std::size_t i = 1; i < keyframes.size(); ++i) {
        if (f <= keyframes[i].first) {
          const auto& [f0, v0] = keyframes[i - 1];
          const auto& [f1, v1] = keyframes[i];
          return v0 + (v1 - v0) * (f - f0) / (f1 - f0);
        }
      }
      return keyframes.back().second;
    }
  }
  return 0.0;
}

VecX MotionLaw::driving_values(int frame) const {
  VecX v(static_cast<Eigen::Index>(driving.size()));
  for (std::size_t d = 0; d < driving.size(); ++d) v[static_cast<Eigen::Index>(d)] = driving[d].value_at(frame);
  return v;
}

SE3 MotionLaw::base_pose(int frame) const {
  if (base_keyframes.empty()) return SE3::Identity();
  const double f = frame;
  if (f <= base_keyframes.front().frame) return base_keyframes.front().T_world_base;
  for (std::size_t i = 1; i < base_keyframes.size(); ++i) {
    const BaseKeyframe& a = base_keyframes[i - 1];
    const BaseKeyframe& b = base_keyframes[i];
    if (f <= b.frame) {
      const double s = (f - a.frame) / (b.frame - a.frame);
      const Twist xi = log_se3(a.T_world_base.inverse() * b.T_world_base);
      return a.T_world_base * exp_se3(s * xi);
    }
  }
  return base_keyframes.back().T_world_base;
}

SE3 look_at_T_cam_world(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 view = target - eye;
  if (!view.allFinite() || !up.allFinite() || view.norm() < 1e-12) throw InputError("look_at: expected eye and target to differ");
  const Vec3 z = view.normalized();
  const Vec3 up_perp = up - up.dot(z) * z;
  if (up_perp.norm() < 1e-9 * up.norm() || up.norm() < 1e-12) throw InputError("look_at: expected an up direction not parallel to the viewing direction");
  const Vec3 y = -up_perp.normalized();  // image y points down
  const Vec3 x = y.cross(z);
  SE3 T_world_cam = SE3::Identity();
  T_world_cam.linear().col(0) = x;
  T_world_cam.linear().col(1) = y;
  T_world_cam.linear().col(2) = z;
  T_world_cam.translation() = eye;
  return T_world_cam.inverse();
}

namespace {

/// The "mechanism" of a scenario or tracking model file: a file name
/// relative to it, or an embedded mechanism object.
MechanismModel mechanism_of(const jr::Context& ctx, const json& root, const std::filesystem::path& dir,
                            std::vector<std::string>* warnings) {
  const json& mj = jr::require(ctx, root, "", "mechanism", "a mechanism file name or an embedded mechanism object");
  if (mj.is_string()) {
    const std::filesystem::path mpath = dir / mj.get<std::string>();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(mpath, ec)) {
      jr::fail(ctx, "mechanism", "mechanism file '" + mpath.string() + "' does not exist (expected a path relative to " + ctx.file + ")");
    }
    return load_mechanism(mpath, warnings);
  }
  if (!mj.is_object()) jr::fail(ctx, "mechanism", "expected a file name or an object, got " + std::string(mj.type_name()));
  return parse_mechanism_json(ctx, mj, "mechanism", dir);
}

}  // namespace

Scenario load_tracking_model(const std::filesystem::path& path) {
  const json root = json_read::parse_file(path);
  Scenario sc;
  sc.source = std::filesystem::absolute(path).lexically_normal();
  const jr::Context ctx{path.string(), &sc.warnings};
  if (!root.is_object()) jr::fail(ctx, "", "expected a tracking model object");
  jr::expect_object(ctx, root, "", {"format", "name", "description", "mechanism", "tracker"});
  const std::string fmt = jr::string(ctx, jr::require(ctx, root, "", "format", "\"lctrack-model/1\""), "format");
  if (fmt != kTrackingModelFormat) jr::fail(ctx, "format", "expected \"lctrack-model/1\", got \"" + fmt + "\"");
  sc.set_mechanism_model(mechanism_of(ctx, root, sc.source.parent_path(), &sc.warnings));
  sc.name = jr::string_or(ctx, root, "", "name", sc.mechanism.name);
  sc.description = jr::string_or(ctx, root, "", "description", "");
  if (const json* t = jr::optional(root, "tracker"))
    sc.tracker = parse_tracker_options(*t, ctx.file, "tracker", TrackerOptions(), ctx.warnings);
  return sc;
}

Scenario load_scenario(const std::filesystem::path& path, const std::string& preset) {
  json root = json_read::parse_file(path);
  Scenario sc;
  sc.source = std::filesystem::absolute(path).lexically_normal();
  const jr::Context ctx{path.string(), &sc.warnings};
  const std::filesystem::path dir = sc.source.parent_path();
  if (!root.is_object()) jr::fail(ctx, "", "expected a scenario object");

  // Presets: a merge patch over the top level, applied before anything is read.
  if (const json* presets = jr::optional(root, "presets")) {
    if (!presets->is_object()) jr::fail(ctx, "presets", "expected an object {name: overrides}");
    for (auto it = presets->begin(); it != presets->end(); ++it) {
      if (!it.value().is_object()) jr::fail(ctx, jr::join("presets", it.key()), "expected an object of overrides");
      sc.preset_names.push_back(it.key());
    }
  }
  if (!preset.empty()) {
    const json* presets = jr::optional(root, "presets");
    const json* patch = presets ? jr::optional(*presets, preset) : nullptr;
    if (!patch) {
      std::string names;
      for (const auto& n : sc.preset_names) names += (names.empty() ? "" : ", ") + n;
      jr::fail(ctx, "presets", "unknown preset '" + preset + "' (expected one of: " + (names.empty() ? "none defined" : names) + ")");
    }
    const json p = *patch;
    root.merge_patch(p);
    sc.preset = preset;
  }

  jr::expect_object(ctx, root, "", {"format", "name", "description", "preset", "mechanism", "ground_plane", "motion", "cameras",
                                    "scene", "tracker", "gates", "presets"});
  const std::string fmt = jr::string(ctx, jr::require(ctx, root, "", "format", "\"lctrack-scenario/1\""), "format");
  if (fmt != "lctrack-scenario/1") jr::fail(ctx, "format", "expected \"lctrack-scenario/1\", got \"" + fmt + "\"");
  sc.name = jr::string(ctx, jr::require(ctx, root, "", "name", "the scenario's name"), "name");
  sc.description = jr::string_or(ctx, root, "", "description", "");
  if (preset.empty()) sc.preset = jr::string_or(ctx, root, "", "preset", "");

  sc.set_mechanism_model(mechanism_of(ctx, root, dir, &sc.warnings));

  if (const json* g = jr::optional(root, "ground_plane")) {
    jr::expect_object(ctx, *g, "ground_plane", {"normal", "point_m"});
    GroundPlane plane;
    plane.normal_world = jr::direction(ctx, jr::require(ctx, *g, "ground_plane", "normal", "the plane's normal in world coordinates"), "ground_plane.normal");
    if (const json* p = jr::optional(*g, "point_m")) plane.point_world = jr::vec3(ctx, *p, "ground_plane.point_m");
    sc.ground_plane = plane;
  }
  // A recording needs neither: its tracking model is a "lctrack-model/1" file.
  const char* const kRecordingHint = "; a model for tracking a recording needs none: \"format\": \"lctrack-model/1\"";
  sc.motion = parse_motion(ctx, jr::require(ctx, root, "", "motion", std::string("the motion law") + kRecordingHint), "motion",
                           sc.mechanism_model());
  const json& cams = jr::require(ctx, root, "", "cameras", std::string("an array of cameras (a stereo rig: two)") + kRecordingHint);
  if (!cams.is_array() || cams.empty()) jr::fail(ctx, "cameras", "expected a non-empty array of cameras");
  for (std::size_t i = 0; i < cams.size(); ++i) {
    sc.cameras.push_back(parse_camera(ctx, cams[i], jr::join("cameras", i)));
    if (sc.cameras.back().name.empty()) sc.cameras.back().name = "cam" + std::to_string(i);
  }
  if (const json* s = jr::optional(root, "scene")) sc.scene = parse_scene(ctx, *s, "scene");
  if (const json* t = jr::optional(root, "tracker"))
    sc.tracker = parse_tracker_options(*t, ctx.file, "tracker", TrackerOptions(), ctx.warnings);
  if (const json* g = jr::optional(root, "gates")) sc.gates = parse_gates(ctx, *g, "gates");
  return sc;
}

namespace {

/// The first path below `path` where a and b differ, with both values ("" if equal).
std::string first_difference(const json& a, const json& b, const std::string& path) {
  if (a == b) return "";
  const auto shown = [](const json& j) {
    std::string t = j.dump();
    return t.size() > 80 ? t.substr(0, 77) + "..." : t;
  };
  if (a.is_object() && b.is_object()) {
    for (auto it = b.begin(); it != b.end(); ++it) {
      const auto other = a.find(it.key());
      if (other == a.end()) return jr::join(path, it.key()) + ": missing, expected " + shown(*it);
      const std::string d = first_difference(*other, *it, jr::join(path, it.key()));
      if (!d.empty()) return d;
    }
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return jr::join(path, it.key()) + ": " + shown(*it) + ", expected no such key";
    }
  }
  if (a.is_array() && b.is_array()) {
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      const std::string d = first_difference(a[i], b[i], jr::join(path, i));
      if (!d.empty()) return d;
    }
    if (a.size() != b.size()) {
      return (path.empty() ? std::string("(root)") : path) + ": " + std::to_string(a.size()) + " elements, expected " + std::to_string(b.size());
    }
  }
  return (path.empty() ? std::string("(root)") : path) + ": " + shown(a) + ", expected " + shown(b);
}

}  // namespace

std::string scenario_text_difference(const std::string& a, const std::string& b, const std::string& a_source) {
  if (a == b) return "";
  jr::check_nesting(a, a_source);
  const json ja = json::parse(a, nullptr, false, true), jb = json::parse(b, nullptr, false, true);
  if (ja.is_discarded() || jb.is_discarded()) return std::string(ja.is_discarded() ? "the first" : "the second") + " text is not JSON";
  const std::string d = first_difference(ja, jb, "");
  // Equal JSON in other text (spacing, number spelling): still not the same file.
  return d.empty() ? "the same JSON, written differently" : d;
}

std::string scenario_text(const Scenario& sc, const std::filesystem::path& path) {
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  ojson j;
  j["format"] = "lctrack-scenario/1";
  j["name"] = sc.name;
  if (!sc.description.empty()) j["description"] = sc.description;
  if (!sc.preset.empty()) j["preset"] = sc.preset;
  j["mechanism"] = mechanism_to_json(sc.mechanism_model(), dir);
  if (sc.ground_plane) {
    j["ground_plane"] = {{"normal", jr::to_array(sc.ground_plane->normal_world)}, {"point_m", jr::to_array(sc.ground_plane->point_world)}};
  }
  ojson motion;
  motion["frames"] = sc.motion.frames;
  motion["fps"] = sc.motion.fps;
  ojson driving = ojson::array();
  for (const DrivingLaw& law : sc.motion.driving) driving.push_back(driving_to_json(law, sc.mechanism));
  motion["driving"] = driving;
  ojson keys = ojson::array();
  for (const BaseKeyframe& k : sc.motion.base_keyframes) keys.push_back({{"frame", k.frame}, {"pose", jr::to_pose(k.T_world_base)}});
  motion["base"] = {{"keyframes", keys}};
  j["motion"] = motion;
  ojson cams = ojson::array();
  for (const CameraSpec& c : sc.cameras) {
    ojson cj;
    cj["name"] = c.name;
    cj["image_size"] = ojson::array({c.camera.width, c.camera.height});
    cj["fx"] = c.camera.K(0, 0);
    cj["fy"] = c.camera.K(1, 1);
    cj["cx"] = c.camera.K(0, 2);
    cj["cy"] = c.camera.K(1, 2);
    cj["distortion"] = c.distortion;
    cj["T_cam_world"] = jr::to_row_major(c.camera.T_cam_world);
    cj["depth"] = depth_to_json(c.depth);
    cams.push_back(cj);
  }
  j["cameras"] = cams;
  ojson scene;
  scene["background"] = sc.scene.background == Background::kPlain ? "plain" : "clutter";
  scene["background_color"] = ojson::array({sc.scene.background_color.x(), sc.scene.background_color.y(), sc.scene.background_color.z()});
  scene["distractors"] = sc.scene.distractors;
  scene["occluder"] = {{"enabled", sc.scene.occluder.enabled}, {"kind", sc.scene.occluder.kind},
                       {"start_frame", sc.scene.occluder.start_frame}, {"end_frame", sc.scene.occluder.end_frame}};
  ojson lights = ojson::array();
  for (const LightSpec& l : sc.scene.lights) lights.push_back({{"direction", jr::to_array(l.direction_world)}, {"intensity", l.intensity}});
  scene["lights"] = lights;
  scene["ambient"] = sc.scene.ambient;
  scene["noise_sigma_8bit"] = sc.scene.noise_sigma;
  scene["blur_sigma_px"] = sc.scene.blur_sigma_px;
  scene["seed"] = sc.scene.seed;
  j["scene"] = scene;
  j["tracker"] = tracker_options_json(sc.tracker);
  ojson gates = ojson::object();
  const auto put = [&gates](const char* key, const std::optional<double>& v) {
    if (v) gates[key] = *v;
  };
  put("joint_angle_rms_deg", sc.gates.joint_angle_rms_deg);
  put("joint_angle_max_deg", sc.gates.joint_angle_max_deg);
  put("joint_offset_rms_mm", sc.gates.joint_offset_rms_mm);
  put("base_translation_rms_mm", sc.gates.base_translation_rms_mm);
  put("base_rotation_rms_deg", sc.gates.base_rotation_rms_deg);
  put("constraint_deviation_mean_mm", sc.gates.constraint_deviation_mean_mm);
  put("soft_hard_max_deg", sc.gates.soft_hard_max_deg);
  put("off_soft_ratio_min", sc.gates.off_soft_ratio_min);
  put("ground_plane_mean_mm", sc.gates.ground_plane_mean_mm);
  put("tracked_joint_angle_rms_deg", sc.gates.tracked_joint_angle_rms_deg);
  put("lost_flag_recall_min", sc.gates.lost_flag_recall_min);
  put("lost_flag_false_alarm_max", sc.gates.lost_flag_false_alarm_max);
  if (sc.gates.max_lost_frames) gates["max_lost_frames"] = *sc.gates.max_lost_frames;
  if (sc.gates.min_recovered) gates["min_recovered"] = *sc.gates.min_recovered;
  j["gates"] = gates;
  return jr::dump_pretty(j);
}

std::optional<Background> background_from_name(const std::string& name) {
  if (name == "plain") return Background::kPlain;
  if (name == "clutter") return Background::kClutter;
  return std::nullopt;
}

void save_scenario(const Scenario& sc, const std::filesystem::path& path) {
  write_text_atomic(path, scenario_text(sc, path));
}

LensCheck check_lens_distortion(const std::vector<double>& D, const Mat3& K, int width, int height) {
  const double r_image = image_corner_radius(K, width, height);
  const RadialCoverage c = radial_coverage(D, r_image);  // one scan of the radial map
  LensCheck out;
  char text[512];
  if (c.fold >= 0) {
    std::snprintf(text, sizeof(text),
                  "folds the image: its radial distortion stops growing at normalised radius %.3g (%.0f px from the principal point at fx "
                  "%.6g), inside the image (the farthest corner at %.3g), so one ring of pixels would show two of the scene; expected a "
                  "lens whose distortion grows over the whole image (a sign or a coefficient mistyped?)",
                  c.fold, c.fold * K(0, 0), K(0, 0), r_image);
    out.error = text;
  } else if (c.reach < 0) {
    std::snprintf(text, sizeof(text),
                  "shrinks the image more than tenfold: the farthest corner (normalised radius %.3g) shows no point within 10 times that "
                  "radius; expected a lens whose distortion covers the image (a coefficient mistyped?)",
                  r_image);
    out.error = text;
  } else if (const double shift = std::abs(r_image / c.reach - 1.0); shift > 0.5) {
    std::snprintf(text, sizeof(text),
                  "the lens distortion moves the image's farthest corner by %.0f %% of its distance from the principal point "
                  "(%s distortion): check the coefficients and their order, k1 k2 p1 p2 [k3 ...] as OpenCV writes them",
                  100.0 * shift, c.reach < r_image ? "pincushion" : "barrel");
    out.warning = text;
  }
  return out;
}

}  // namespace lct
