#pragma once
/// Scenario files (format "lctrack-scenario/1", see scenarios/README.md): a
/// mechanism (referenced or embedded), the motion law, the stereo cameras,
/// the scene dressing, the tracker options (scenarios/tracker_options.hpp), the CI gate thresholds and named
/// presets. load_scenario returns validated structs; nothing downstream
/// sees JSON.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.hpp"
#include "core/mechanism.hpp"
#include "core/pose_solver.hpp"
#include "scenarios/mechanism_io.hpp"
#include "core/mesh.hpp"
#include "scenarios/tracker_options.hpp"

namespace lct {

/// The law of one driving joint over the frame index f (internal units:
/// rad or m).
struct DrivingLaw {
  enum class Type {
    kConstantSpeed,  ///< value = start + speed_per_frame · f
    kSinusoid,       ///< value = center + amplitude · sin(2π f / period_frames + phase)
    kKeyframes       ///< piecewise linear through (frame, value), held outside
  };
  int joint = 0;  ///< joint index in the mechanism
  Type type = Type::kConstantSpeed;
  double start = 0.0;            ///< kConstantSpeed, rad or m
  double speed_per_frame = 0.0;  ///< kConstantSpeed, rad or m per frame
  double center = 0.0;           ///< kSinusoid, rad or m
  double amplitude = 0.0;        ///< kSinusoid, rad or m
  double period_frames = 1.0;    ///< kSinusoid, frames (> 0)
  double phase = 0.0;            ///< kSinusoid, rad
  std::vector<std::pair<double, double>> keyframes;  ///< kKeyframes: (frame, value), frames increasing
  /// From this frame on the value stays at its value here (-1: never).
  int hold_from_frame = -1;

  double value_at(int frame) const;
};

/// A base pose at a frame; poses between keyframes follow the SE(3) geodesic
/// T_a · exp(s · log(T_a⁻¹ T_b)), s ∈ [0, 1] linear in the frame.
struct BaseKeyframe {
  double frame = 0.0;
  SE3 T_world_base = SE3::Identity();
};

struct MotionLaw {
  int frames = 1;      ///< number of frames of the sequence
  double fps = 25.0;   ///< frames per second (for time stamps only)
  std::vector<DrivingLaw> driving;  ///< one per driving joint, in the order of AssemblySpec::driving_joints
  /// At least one; held before the first and after the last.
  std::vector<BaseKeyframe> base_keyframes{BaseKeyframe{}};

  /// Driving values at a frame, in the order of `driving`.
  VecX driving_values(int frame) const;
  /// T_world_base at a frame.
  SE3 base_pose(int frame) const;
};

/// How synth's depth images differ from the exact Z (synth/depth_sensor.hpp
/// applies it, in this order): a structured-light sensor's missing pixels
/// and axial noise. "noise" of a camera's "depth" object.
struct DepthNoise {
  /// false: the exact Z wherever something is drawn (still quantised); the
  /// fields below are then not used.
  bool enabled = true;
  /// Axial σ at reference_z_m, mm (≥ 0; 0: no noise): σ_z(Z) =
  /// sigma_mm · (Z / reference_z_m)², growing with Z² as in structured light.
  double sigma_mm = 1.5;
  double reference_z_m = 0.5;  ///< m, > 0
  /// Pixels on each side of a depth discontinuity that become 0 (0: none),
  /// in 0..limits::kMaxImageSide.
  int edge_px = 1;
  /// A discontinuity: two 4-neighbours whose true Z differ by more, mm (> 0).
  double edge_jump_mm = 10.0;
  /// Pixels whose surface normal makes more than this with the viewing ray
  /// become 0, deg, in (0, 90] (90: none).
  double grazing_deg = 75.0;
  /// Fraction of the pixels that become 0 at random, [0, 1].
  double dropout = 0.0;
};

/// The depth images synth writes for one camera (DIR/depthN/, uint16 PNG:
/// value × scale_mm = camera-frame Z in mm, 0 = no measurement; registered
/// to the colour camera: docs/sequence.md). A camera's "depth" object.
struct DepthSpec {
  bool enabled = false;
  double scale_mm = 0.1;  ///< mm per unit, in (0, limits::kMaxDepthScaleMm]
  DepthNoise noise;
};

/// One camera of the rig: the ideal pinhole (core) plus OpenCV distortion.
struct CameraSpec {
  std::string name;
  PinholeCamera camera;         ///< K (pixels), width, height, T_cam_world
  std::vector<double> distortion;  ///< OpenCV coefficients (0, 4, 5, 8, 12 or 14), applied by synth
  DepthSpec depth;              ///< synth's depth images of this camera (off by default)
};

enum class Background { kPlain, kClutter };

/// "plain" / "clutter" (scenario files and `synth --background`); nullopt otherwise.
std::optional<Background> background_from_name(const std::string& name);

/// A moving occluder (e.g. a hand) in front of the mechanism.
struct OccluderSpec {
  bool enabled = false;
  std::string kind = "hand";  ///< "hand" or "box"
  int start_frame = 0;        ///< first frame it is in the scene
  int end_frame = -1;         ///< last frame (-1: the last frame of the sequence)
};

struct LightSpec {
  Vec3 direction_world = Vec3(0, 0, -1);  ///< unit, the direction the light travels
  double intensity = 1.0;                 ///< relative, ≥ 0
};

struct SceneSpec {
  Background background = Background::kPlain;
  Eigen::Vector3f background_color{0.5f, 0.5f, 0.5f};  ///< linear RGB in [0, 1] (plain)
  int distractors = 0;      ///< number of moving distractor objects
  OccluderSpec occluder;
  std::vector<LightSpec> lights;
  double ambient = 0.3;     ///< ambient light, relative
  double noise_sigma = 0.0; ///< Gaussian image noise σ in 8-bit grey levels
  double blur_sigma_px = 0.0;  ///< Gaussian blur σ of the colour images, pixels (0: none)
  std::uint64_t seed = 1;   ///< seed of every random choice of the scene
};

/// CI gate thresholds checked by `eval --gate`; an absent value is not gated.
struct GateThresholds {
  std::optional<double> joint_angle_rms_deg;
  std::optional<double> joint_angle_max_deg;
  std::optional<double> joint_offset_rms_mm;
  std::optional<double> base_translation_rms_mm;  ///< a free base's position error
  std::optional<double> base_rotation_rms_deg;    ///< and its rotation error
  std::optional<double> constraint_deviation_mean_mm;
  std::optional<double> soft_hard_max_deg;
  /// Minimum of (mean constraint deviation with --constraints off) / (mean
  /// deviation with soft): the paper's fig. 4 (issue 7: at least 10).
  std::optional<double> off_soft_ratio_min;
  std::optional<double> ground_plane_mean_mm;
  std::optional<int> max_lost_frames;
  /// Leave and return (the loss issue): the least number of frames that
  /// were recovered (not lost right after a lost one), and the joint angle
  /// rms over the frames not flagged lost.
  std::optional<int> min_recovered;
  std::optional<double> tracked_joint_angle_rms_deg;
  /// The lost flag's honesty (eval's "lost_flag"): the least fraction of the
  /// frames off (by > 5 deg, out of every camera's view, or with a fixed
  /// base > 10 mm or 5 deg off) that must be flagged lost, and the largest
  /// fraction of the frames within 2 deg (and not off) that may be.
  std::optional<double> lost_flag_recall_min;
  std::optional<double> lost_flag_false_alarm_max;
};

/// A plane in world coordinates: {x : n · (x − p) = 0}.
struct GroundPlane {
  Vec3 normal_world = Vec3::UnitZ();  ///< unit
  Vec3 point_world = Vec3::Zero();    ///< m
};

/// A scenario is its mechanism (the MechanismModel part: mechanism, link
/// meshes and their files and colours, assembly) plus the scene around it.
struct Scenario : MechanismModel {
  std::string name;
  std::string preset;  ///< the preset applied ("" for none)
  std::string description;

  std::optional<GroundPlane> ground_plane;
  MotionLaw motion;
  std::vector<CameraSpec> cameras;
  SceneSpec scene;
  TrackerOptions tracker;   ///< the "tracker" object: every option of `lctrack track`
  GateThresholds gates;

  std::vector<std::string> preset_names;  ///< presets the file offers
  std::filesystem::path source;           ///< the file it was loaded from
  std::vector<std::string> warnings;      ///< unknown keys and a suspicious lens, with their JSON paths (and flags)

  /// The mechanism part.
  const MechanismModel& mechanism_model() const { return *this; }
  /// Replaces the mechanism part (e.g. with a `--model` file).
  void set_mechanism_model(MechanismModel model) {
    static_cast<MechanismModel&>(*this) = std::move(model);
  }
};

/// Loads a scenario file, applying the named preset first (a JSON merge patch,
/// RFC 7386, over the file's top level; "" for none). The mechanism is
/// "mechanism": "file.json" (relative to the scenario) or an embedded object.
/// Throws InputError naming the file, the JSON path and what was expected.
Scenario load_scenario(const std::filesystem::path& path, const std::string& preset = "");

/// Loads a tracking model for a recording (`track --model FILE`, format
/// "lctrack-model/1"): "mechanism" (a file name relative to it, or embedded)
/// and the "tracker" options, optionally "name" (default: the mechanism's)
/// and "description"; nothing of a synthetic scene (no motion, cameras,
/// scene or gates, which the Scenario leaves at their defaults). Throws
/// InputError naming the file and the JSON path.
Scenario load_tracking_model(const std::filesystem::path& path);

/// What the lens distortion D does to a width x height image of intrinsics
/// K (one scan of its radial map, core/camera.hpp radial_coverage).
struct LensCheck {
  /// For a refusal: "folds the image: ..." when the distortion stops
  /// growing inside the image, or when it covers none of it; else empty.
  std::string error;
  /// When there is no error and D moves the image's farthest corner by more
  /// than half its distance from the principal point (radially): a lens
  /// that strong is more often a mistyped coefficient; else empty.
  std::string warning;
};
LensCheck check_lens_distortion(const std::vector<double>& D, const Mat3& K, int width, int height);

/// Writes the scenario (mechanism embedded, mesh paths relative to the new
/// file's folder, no presets) so that load_scenario gives it back. Atomic.
void save_scenario(const Scenario& scenario, const std::filesystem::path& path);
/// The text save_scenario would write to `path`.
std::string scenario_text(const Scenario& scenario, const std::filesystem::path& path);
/// Where two scenario texts (e.g. a sequence's scenario.json and the
/// scenario_text of a run) first differ: "motion.frames: 40, expected 60"
/// (the JSON path, a's value, b's value); "" when they are equal. A text
/// that is not JSON is named as such; a nested too deep throws InputError
/// naming a_source (json_read's check_nesting).
std::string scenario_text_difference(const std::string& a, const std::string& b, const std::string& a_source);

/// Camera pose looking from `eye` at `target` (world, m) with `up` roughly up
/// in the image: OpenCV axes (z forward, y down, x right). Throws InputError
/// when eye == target or up is parallel to the viewing direction.
SE3 look_at_T_cam_world(const Vec3& eye, const Vec3& target, const Vec3& up);

}  // namespace lct
