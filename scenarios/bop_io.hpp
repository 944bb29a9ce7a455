#pragma once
/// The files of a BOP dataset (the BOP-scenewise format of the BOP toolkit,
/// docs/bop_datasets_format.md there) as `lctrack export-bop` writes them,
/// and lctrack's two additions: the object registry that keeps object ids
/// stable across exports, and each scene's articulation (scene_joints.json).
/// docs/bop.md is the contract: every file, key and unit. Units are BOP's:
/// millimetres for translations and models, depth_scale in mm per unit.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/camera.hpp"
#include "core/types.hpp"
#include "scenarios/mechanism_io.hpp"

namespace lct::bop {

inline constexpr const char* kObjectRegistryFormat = "lctrack-bop-objects/1";
inline constexpr const char* kSceneJointsFormat = "lctrack-bop-joints/1";

/// The file names of a dataset and of a scene, and BOP's keys: one list for
/// the writers here, the reader of the registry and models_info, and docs/bop.md.
namespace keys {
inline constexpr const char* kModelsDir = "models";
inline constexpr const char* kModelsInfo = "models_info.json";
inline constexpr const char* kCameraJson = "camera.json";
inline constexpr const char* kObjectRegistry = "lctrack_objects.json";
inline constexpr const char* kSceneCamera = "scene_camera.json";
inline constexpr const char* kSceneGt = "scene_gt.json";
inline constexpr const char* kSceneGtInfo = "scene_gt_info.json";
inline constexpr const char* kSceneJoints = "scene_joints.json";
inline constexpr const char* kRgbDir = "rgb";
inline constexpr const char* kDepthDir = "depth";
inline constexpr const char* kMaskDir = "mask";
inline constexpr const char* kMaskVisibDir = "mask_visib";
// scene_camera.json
inline constexpr const char* kCamK = "cam_K";
inline constexpr const char* kCamRw2c = "cam_R_w2c";
inline constexpr const char* kCamTw2c = "cam_t_w2c";
inline constexpr const char* kDepthScale = "depth_scale";
// scene_gt.json
inline constexpr const char* kObjId = "obj_id";
inline constexpr const char* kCamRm2c = "cam_R_m2c";
inline constexpr const char* kCamTm2c = "cam_t_m2c";
// scene_gt_info.json
inline constexpr const char* kBboxObj = "bbox_obj";
inline constexpr const char* kBboxVisib = "bbox_visib";
inline constexpr const char* kPxCountAll = "px_count_all";
inline constexpr const char* kPxCountValid = "px_count_valid";
inline constexpr const char* kPxCountVisib = "px_count_visib";
inline constexpr const char* kVisibFract = "visib_fract";
// models_info.json
inline constexpr const char* kDiameter = "diameter";
inline constexpr const char* kMin[3] = {"min_x", "min_y", "min_z"};
inline constexpr const char* kSize[3] = {"size_x", "size_y", "size_z"};
}  // namespace keys

/// models/obj_OBJID.ply, 6 digits.
std::string model_file_name(int obj_id);
/// A scene's folder name, SCENEID with 6 digits; also an image's name
/// (IMID.png) without the extension.
std::string six_digits(int id);
/// A mask's file name, IMID_GTID.png.
std::string mask_file_name(int image_id, int gt_id);

/// One object model's entry of models_info.json, mm.
struct ModelInfo {
  double diameter = 0.0;  ///< the largest distance between two vertices
  Vec3 min = Vec3::Zero();
  Vec3 size = Vec3::Zero();
  bool operator==(const ModelInfo&) const = default;
};

/// models_info.json, by object id; an absent file is an empty map. Throws
/// InputError naming the file and the JSON path.
std::map<int, ModelInfo> read_models_info(const std::filesystem::path& path);
void write_models_info(const std::filesystem::path& path, const std::map<int, ModelInfo>& info);

/// An object of the dataset: which link of which mechanism it is, and a
/// digest of its PLY's bytes (the same link exported again must be the same
/// model).
struct ObjectRecord {
  int obj_id = 0;
  std::string mechanism;
  std::string link;
  std::uintmax_t ply_bytes = 0;
  std::string ply_fnv1a64;  ///< 16 hex digits
};

/// lctrack_objects.json; an absent file is no object. Throws InputError
/// naming the file and the JSON path (also for a duplicate id or link).
std::vector<ObjectRecord> read_object_registry(const std::filesystem::path& path);
void write_object_registry(const std::filesystem::path& path, const std::vector<ObjectRecord>& objects);

/// FNV-1a, 64 bits, as 16 lower-case hex digits.
std::string fnv1a64_hex(const std::string& bytes);

/// The dataset's camera.json (BOP: for sensor simulation only): fx, fy, cx,
/// cy, width, height, depth_scale.
void write_camera_json(const std::filesystem::path& path, const PinholeCamera& camera, double depth_scale_mm);

/// One annotated object instance of an image (scene_gt.json and
/// scene_gt_info.json, in the same order: its index is the GTID).
struct Instance {
  int obj_id = 0;
  SE3 T_cam_model = SE3::Identity();  ///< metres; written as cam_R_m2c and cam_t_m2c in mm
  /// scene_gt_info.json, the BOP toolkit's conventions (calc_gt_info.py): a
  /// box is [x, y, w, h] with w = x_max − x_min of the pixels (so one pixel
  /// has w = 0), [-1, -1, -1, -1] when nothing of the object is visible.
  std::array<int, 4> bbox_obj{-1, -1, -1, -1};
  std::array<int, 4> bbox_visib{-1, -1, -1, -1};
  std::int64_t px_count_all = 0;    ///< the whole silhouette, beyond the image too
  std::int64_t px_count_valid = 0;  ///< silhouette pixels in the image with a depth value
  std::int64_t px_count_visib = 0;
  double visib_fract = 0.0;         ///< px_count_visib / px_count_all (0 when all is 0)
};

/// One image of a scene.
struct SceneImage {
  int image_id = 0;
  PinholeCamera camera;       ///< K and T_cam_world (cam_R_w2c, cam_t_w2c)
  double depth_scale_mm = 0.1;
  std::vector<Instance> instances;
  // Articulation (scene_joints.json).
  int frame = 0;              ///< the sequence's frame
  SE3 T_world_base = SE3::Identity();
  VecX joints;                ///< rad or m, the mechanism's joint order
  double constraint_deviation_m = 0.0;
};

/// A link of the mechanism as the scene's instances see it.
struct SceneLink {
  std::string name;
  int obj_id = -1;  ///< -1: no object (a hidden link, no mesh)
  int gt_id = -1;   ///< its index in every image's instances, -1 for none
  /// Model frame in the link frame (m): the model is the link's mesh with
  /// its origin moved to its bounding box's centre (BOP's convention).
  SE3 T_link_model = SE3::Identity();
};

struct Scene {
  int scene_id = 0;
  int camera_index = 0;
  std::string camera_name;
  std::string sequence;  ///< the exported sequence, as given
  std::vector<SceneLink> links;
  std::vector<SceneImage> images;
};

/// Writes scene_camera.json, scene_gt.json, scene_gt_info.json and
/// scene_joints.json into `scene_dir` (each through a temporary name).
/// `model` is the mechanism written into scene_joints.json, with mesh paths
/// relative to scene_dir.
void write_scene_files(const std::filesystem::path& scene_dir, const Scene& scene, const MechanismModel& model);

}  // namespace lct::bop
