#pragma once
/// Renders the dressed stereo scene of a scenario at one frame: the
/// mechanism, a background plane (plain or clutter texture) behind it,
/// moving distractor arms between the two, an occluding hand in front,
/// lighting variation, Gaussian noise and lens distortion.
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "render/renderer.hpp"
#include "scenarios/scenario.hpp"
#include "synth/dressing.hpp"

namespace lct::synth {

/// Labels of the dressing in the renderer's id buffer (links use 1..L).
inline constexpr int kBackgroundLabel = 60000;
inline constexpr int kDistractorLabel = 60001;  ///< + index of the distractor
inline constexpr int kOccluderLabel = 65000;

struct CameraImages {
  cv::Mat color;  ///< CV_8UC3 BGR, as the camera records it (distorted when D is set)
  cv::Mat mask;   ///< CV_8UC1 visible labels: 0 background or dressing, k + 1 for link k
  /// CV_16UC1, only for a camera with depth (CameraSpec::depth; empty
  /// otherwise): value × depth.scale_mm = camera-frame Z in mm of whatever
  /// `color` shows at the same pixel (dressing and background included),
  /// 0 = no measurement (synth/depth_sensor.hpp, docs/sequence.md).
  cv::Mat depth;
};

/// The background plane {x : normal · (x − point) = 0}, world frame (m).
struct BackgroundPlane {
  Vec3 normal_world = Vec3::UnitZ();  ///< unit: camera 0's optical axis
  Vec3 point_world = Vec3::Zero();
};

class SceneRenderer {
 public:
  /// Uploads the mechanism and builds the dressing for the scenario's scene
  /// (deterministic for scene.seed). Throws InputError when the scenario's
  /// cameras cannot be rendered (no camera, size beyond 4096, > 254 links for
  /// 8-bit masks).
  explicit SceneRenderer(const Scenario& scenario);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// Renders every camera at `frame` with the link poses of that frame.
  std::vector<CameraImages> render(int frame, const std::vector<SE3>& T_world_link);

  /// Where the background plane is: facing camera 0, 1.6 times as far from
  /// it as the object along its optical axis.
  const BackgroundPlane& background_plane() const { return background_plane_; }

  /// Seconds spent in GL rendering and in dressing (noise, distortion) so far.
  double render_seconds() const { return render_seconds_; }
  double dressing_seconds() const { return dressing_seconds_; }

 private:
  struct Arm {
    int upper = -1, lower = -1;  ///< static mesh handles
    Vec3 shoulder_world;
    Vec3 swing_axis_world;
    Vec3 rest_direction_world;
    double upper_len = 0.0, lower_len = 0.0, phase = 0.0, speed = 0.0;
  };
  void build_background();
  void build_distractors();
  void build_occluder();
  void pose_dressing(int frame);
  render::Lighting base_lighting() const;

  const Scenario& scenario_;
  std::unique_ptr<render::Renderer> renderer_;
  std::vector<DistortionMaps> distortion_;  ///< per camera; empty maps when D is zero
  std::vector<cv::Mat> background_;         ///< per camera: the background plane alone, rendered once
  /// Per camera with depth: the plane's Z (CV_32FC1) and, when the depth
  /// noise needs them, its normals (CV_32FC3), rendered with background_.
  std::vector<cv::Mat> background_depth_, background_normals_;
  BackgroundPlane background_plane_;
  cv::Mat background_scaled_, nothing_drawn_;  ///< per-frame scratch
  render::RenderOutput buffers_;  ///< the last render's ids, depth and normals, reused (no page faults per frame)
  std::vector<Arm> arms_;
  int occluder_ = -1;
  Vec3 object_center_world_ = Vec3::Zero();
  Vec3 view_dir_world_ = Vec3::UnitZ();  ///< camera 0's optical axis
  Vec3 right_world_ = Vec3::UnitX(), down_world_ = Vec3::UnitY();
  double object_distance_ = 1.0;        ///< camera 0 to object centre, m
  double render_seconds_ = 0.0;
  double dressing_seconds_ = 0.0;
};

}  // namespace lct::synth
