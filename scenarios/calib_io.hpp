#pragma once
/// Camera calibration files: the contract's calib.yaml (cv::FileStorage YAML)
/// and OpenCV stereo_calib output (intrinsics.yml, extrinsics.yml) for real
/// recordings.
#include <filesystem>
#include <optional>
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
/// D_i (1xN; 1x5 zeros when empty), T_cam_world_i (4x4), and for two cameras
/// R (3x3) and T (3x1). Atomic (temporary name, then rename).
void write_calib_yaml(const Calibration& calib, const std::filesystem::path& path);

/// Reads calib.yaml and validates it: sizes, finite values, rigid T_cam_world,
/// D with 4, 5, 8, 12 or 14 coefficients, positive image size, and R/T (when
/// present) agreeing with the two T_cam_world to 1e-6. Throws InputError
/// naming the file and the key.
Calibration read_calib_yaml(const std::filesystem::path& path);

/// Reads OpenCV stereo_calib output: intrinsics.yml (M1, D1, M2, D2) and
/// extrinsics.yml (R, T: camera 0 → camera 1, T in the calibration's length
/// unit times `unit_to_m`). The world frame is camera 0's. The image size is
/// not in those files and is given. Throws InputError naming file and key.
Calibration read_stereo_calib(const std::filesystem::path& intrinsics, const std::filesystem::path& extrinsics,
                              int image_width, int image_height, double unit_to_m = 1.0);

}  // namespace lct
