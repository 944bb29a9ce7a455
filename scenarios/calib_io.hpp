#pragma once
/// Camera calibration files: the contract's calib.yaml (cv::FileStorage YAML)
/// and OpenCV stereo_calib output (intrinsics.yml, extrinsics.yml) for real
/// recordings.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.hpp"
#include "core/types.hpp"
#include "scenarios/scenario.hpp"

namespace lct {

/// The depth images that come with one colour camera (DIR/depthN/, uint16
/// PNG: value × scale_mm = the depth camera's Z in mm, 0 = no measurement).
struct DepthCalibration {
  double scale_mm = 0.1;  ///< calib.yaml depth_scale_mm_i, > 0
  /// True: depth pixel (u, v) is colour pixel (u, v) of the raw (distorted)
  /// colour image, and Z is the colour camera's (synth writes this).
  /// False: a depth camera of its own, described by the fields below
  /// (calib.yaml depth_K_i, depth_D_i, depth_T_depth_cam_i,
  /// depth_image_width_i, depth_image_height_i; all present or none).
  bool registered = true;
  Mat3 K = Mat3::Identity();          ///< depth camera intrinsics, pixels
  std::vector<double> D;              ///< its OpenCV distortion (may be empty)
  SE3 T_depth_cam = SE3::Identity();  ///< x_depth = T_depth_cam · x_colour (m)
  int image_width = 0;                ///< depth image size, pixels
  int image_height = 0;
};

/// calib.yaml's keys, one list for write_calib_yaml and read_calib_yaml.
/// A per-camera key is its prefix followed by the camera index: K_0,
/// depth_scale_mm_1 (calib_key).
namespace calib_keys {
inline constexpr const char* kNumCameras = "num_cameras";
inline constexpr const char* kImageWidth = "image_width";
inline constexpr const char* kImageHeight = "image_height";
inline constexpr const char* kK = "K_";
inline constexpr const char* kD = "D_";
inline constexpr const char* kTCamWorld = "T_cam_world_";
inline constexpr const char* kStereoR = "R";  ///< two cameras only
inline constexpr const char* kStereoT = "T";
inline constexpr const char* kDepthScaleMm = "depth_scale_mm_";  ///< present: the camera has depth images
// An unregistered depth camera (DepthCalibration::registered false): all
// of these or none, kDepthD optional.
inline constexpr const char* kDepthK = "depth_K_";
inline constexpr const char* kDepthD = "depth_D_";
inline constexpr const char* kDepthTDepthCam = "depth_T_depth_cam_";
inline constexpr const char* kDepthImageWidth = "depth_image_width_";
inline constexpr const char* kDepthImageHeight = "depth_image_height_";
}  // namespace calib_keys

/// Camera i's key of a calib_keys prefix ("K_" and 1 give "K_1").
inline std::string calib_key(const char* prefix, std::size_t i) { return prefix + std::to_string(i); }

struct CalibratedCamera {
  Mat3 K = Mat3::Identity();        ///< pixels
  std::vector<double> D;            ///< OpenCV distortion (4, 5, 8, 12 or 14 coefficients; may be empty)
  SE3 T_cam_world = SE3::Identity();
  /// Set when the sequence has depth images for this camera.
  std::optional<DepthCalibration> depth;
};

struct Calibration {
  int image_width = 0;   ///< pixels
  int image_height = 0;  ///< pixels
  std::vector<CalibratedCamera> cameras;

  /// Camera i as an ideal pinhole (distortion is handled on the images).
  PinholeCamera pinhole(int i) const;
  /// x_cam1 = R x_cam0 + T, as cv::stereoCalibrate returns them (T in m):
  /// T_cam1_cam0 = T_cam_world_1 · T_cam_world_0⁻¹. Needs two cameras.
  Mat3 stereo_R() const;
  Vec3 stereo_T() const;
};

/// The calibration of a scenario's cameras (all must share one image size;
/// throws InputError otherwise).
Calibration calibration_from_scenario(const Scenario& scenario);

/// Writes calib.yaml: num_cameras, image_width, image_height, K_i (3x3),
/// D_i (1xN; 1x5 zeros when empty), T_cam_world_i (4x4), for two cameras
/// R (3x3) and T (3x1), and for a camera with depth depth_scale_mm_i (real)
/// and, when it is not registered, depth_K_i (3x3), depth_D_i (1xN; left
/// out when empty), depth_T_depth_cam_i (4x4), depth_image_width_i and
/// depth_image_height_i. Atomic (temporary name, then rename).
void write_calib_yaml(const Calibration& calib, const std::filesystem::path& path);

/// Reads calib.yaml and validates it: sizes, finite values, rigid T_cam_world,
/// D with 4, 5, 8, 12 or 14 coefficients, positive image size, and R/T (when
/// present) agreeing with the two T_cam_world to 1e-6. depth_scale_mm_i
/// present gives camera i its depth: a number in (0, 100] mm
/// (limits::kMaxDepthScaleMm); the unregistered keys come all or none
/// (depth_D_i optional), only with depth_scale_mm_i, depth_K_i checked like
/// K_i, depth_T_depth_cam_i rigid, the depth image sides in 1..4096. Throws
/// InputError naming the file and the key.
Calibration read_calib_yaml(const std::filesystem::path& path);

/// The length unit of a stereo_calib T: the unit its calibration target's
/// square size was given in (`lctrack track --calib-unit m|mm`).
enum class CalibUnit { kMetre, kMillimetre };

/// "m" or "mm", as the flag writes it.
const char* calib_unit_symbol(CalibUnit unit);
/// The unit of "m" or "mm"; InputError naming `what` otherwise.
CalibUnit parse_calib_unit(const std::string& symbol, const std::string& what);

/// The stereo baselines a calibration may have, in metres: 1 mm to 5 m. A
/// baseline outside is a T read in the wrong unit, far more often than a rig.
inline constexpr double kMinStereoBaselineM = 1e-3, kMaxStereoBaselineM = 5.0;

/// Reads OpenCV stereo_calib output: intrinsics.yml (M1, D1, M2, D2) and
/// extrinsics.yml (R, T: camera 0 → camera 1, T in `unit`). The world frame
/// is camera 0's. The image size is not in those files and is given. Throws
/// InputError naming file and key, also for a baseline |T| outside
/// kMinStereoBaselineM..kMaxStereoBaselineM, naming the unit probably meant.
Calibration read_stereo_calib(const std::filesystem::path& intrinsics, const std::filesystem::path& extrinsics,
                              int image_width, int image_height, CalibUnit unit = CalibUnit::kMetre);

}  // namespace lct
