#pragma once
/// The per-frame tracking loop (sect. 2.4, 2.5 and 3 of the reference
/// paper): predict the state, then for a few outer iterations render the
/// model in every camera, segment with the projected silhouette as shape
/// prior, find contour correspondences and solve the whole chain with the
/// point-on-line constraint rows in the same least-squares system (eq. 7 +
/// 12), soft by default.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.hpp"
#include "core/mechanism.hpp"
#include "core/pose_solver.hpp"
#include "render/renderer.hpp"
#include "core/mesh.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"
#include "tracker/sequence.hpp"
#include "tracker/tracker_camera.hpp"

namespace lct {

struct TrackerOptions {
  ConstraintMode constraints = ConstraintMode::kSoft;  ///< soft (the paper), hard or off
  double constraint_weight = kDefaultConstraintWeight;  ///< w of the soft constraint rows, dimensionless
  bool fix_base = false;          ///< hold the base pose (e.g. the piston's engine) fixed
  int outer_iterations = 5;       ///< at most this many render → segment → correspond → solve rounds per frame, ≥ 1
  /// The outer rounds of a frame stop early once a solve moved no model
  /// point (the ROI points of the tracked links) by more than this many
  /// pixels in any camera: another round would render, segment and solve
  /// the same picture again. The last round's render is then also the final
  /// silhouette for silhouette_iou (it is at most this far from the solved
  /// state). 0: always outer_iterations rounds (and a final render). px, ≥ 0.
  /// Measured (640×480 piston, 60 frames): 0.02 px keeps the crank rms of 5
  /// fixed rounds (0.114° vs 0.119°) in 2 rounds for most frames; 0.1 px
  /// stops after one round and doubles it (0.20°).
  double convergence_px = 0.02;
  /// Threads of the image side (each camera's segmentation and
  /// correspondences run as one job; the tracking thread, which also renders,
  /// takes jobs too), ≥ 1. 2: the two cameras of a stereo rig in parallel.
  int threads = 2;
  int first_frame_extra_iterations = 10;  ///< added on frame 0 (init.json only roughly right), ≥ 0
  int solver_iterations = 10;     ///< LM iterations per solve, ≥ 1
  bool constant_velocity = true;  ///< predict θ (and a free base) with the last frame-to-frame motion; false: start from the last state
  double lost_iou = 0.5;          ///< a frame is lost when some camera's silhouette IoU is below
  bool compare_hard = false;      ///< also solve the final correspondences in hard mode (soft_hard_deg)
  int roi_margin_px = 24;         ///< margin of the render / segmentation ROI around the projected model, px
  CameraStageOptions stage;       ///< segmentation (eq. 8-9) and correspondence options

  bool is_valid(std::string* why) const;
};

/// The scenario's tracker defaults (constraint mode and weight, fix_base,
/// outer iterations, lost IoU, segmentation λ / window / iterations) as options.
TrackerOptions tracker_options_from(const TrackerDefaults& defaults);

/// Time split of one frame, ms.
struct TrackTiming {
  /// segment_ms and correspond_ms are summed over the cameras, whose jobs
  /// run in parallel (TrackerOptions::threads): the split may exceed total_ms.
  double undistort_ms = 0.0, render_ms = 0.0, segment_ms = 0.0, correspond_ms = 0.0, solve_ms = 0.0;
  double total_ms = 0.0;  ///< the whole tracking work of the frame (time_ms)
  double worker_cpu_ms = 0.0;  ///< CPU time of the image-side jobs run on worker threads (not the tracking thread)
};

/// Result of one frame (the fields of track.json's FrameExtras).
struct TrackResult {
  State state;
  int iterations = 0;                 ///< outer iterations
  int solver_iterations = 0;          ///< LM iterations summed over them
  std::vector<int> correspondences;   ///< per camera, of the last iteration
  double residual_px = 0.0;           ///< rms image distance of the final correspondences after the solve
  std::vector<double> silhouette_iou; ///< per camera, final model vs final segmentation
  bool lost = false;
  double soft_hard_deg = 0.0;         ///< with compare_hard: max |θ_soft − θ_hard| over revolute joints
  TrackTiming timing;
};

class Tracker {
 public:
  /// `link_meshes` one per link (empty for hidden links); `cameras` ideal
  /// pinholes of the (undistorted) images. Throws InputError on invalid
  /// options, sizes, or a start state that does not fit the mechanism.
  Tracker(const Mechanism& mechanism, const std::vector<TriMesh>& link_meshes,
          const std::vector<PinholeCamera>& cameras, const TrackerOptions& options, const State& init);
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  /// Tracks one frame from the undistorted images (one per camera, CV_8UC3,
  /// the cameras' size). Frame 0 (the first call) starts from init with the
  /// extra iterations. Never throws for an unusable frame: it is lost and the
  /// previous state kept.
  TrackResult track(const std::vector<cv::Mat>& images);

  const TrackerOptions& options() const { return options_; }
  const Mechanism& mechanism() const { return mechanism_; }
  const std::vector<PinholeCamera>& cameras() const { return cameras_; }
  /// The image-side state of camera c after the last track() (debug output).
  const CameraStage& stage(int c) const { return stages_[c]; }
  /// True when camera c was segmented in the last round of the last track().
  bool segmented(int c) const { return last_segmented_[c]; }
  /// Correspondences of camera c used by the last solve.
  const std::vector<ContourCorrespondence>& correspondences(int c) const { return view_corrs_[c]; }

 private:
  cv::Rect projected_roi(int camera, const State& state, bool* visible);
  /// Renders camera `camera` at `state` in `roi`: every link's ids (and, with
  /// `with_points`, the surface points) into renders_. When there is a static
  /// occluder and `with_tracked`, tracked_renders_ gets the tracked links'
  /// ids alone in `roi`: cropped from this frame's cached render of them
  /// (made once per frame over the first ROI plus a margin — every round on
  /// frame 0, which refines a rough start — so the occluded
  /// mask lags the outer iterations by at most their motion) or re-rendered
  /// when roi leaves the cached region.
  void render_camera(int camera, const State& state, const cv::Rect& roi, bool with_points, bool with_tracked);
  double residual_px(const State& state) const;
  /// Largest image displacement (px) of the ROI points between states a and
  /// b over the cameras (points behind a camera skipped).
  double max_motion_px(const State& a, const State& b);
  /// Image side of camera c in the current round (a worker job).
  void image_side(int c, bool on_worker);
  State predict() const;

  Mechanism mechanism_;
  std::vector<PinholeCamera> cameras_;
  TrackerOptions options_;
  render::Renderer renderer_;          ///< every link
  bool has_occluders_ = false;
  PoseSolver solver_;
  PoseSolver hard_solver_;
  ChainData chain_;
  std::vector<CameraStage> stages_;
  std::vector<std::vector<Vec3>> roi_points_;  ///< per link: mesh vertices (subsampled) for the ROI, link frame
  std::vector<render::RenderOutput> renders_, tracked_renders_, tracked_cache_;
  std::vector<int> tracked_cache_frame_;  ///< frame of each camera's tracked_cache_ (-1: none)
  std::vector<std::vector<ContourCorrespondence>> view_corrs_;
  std::vector<Correspondence> rows_;
  std::vector<bool> last_segmented_;
  State current_, previous_;
  bool has_previous_ = false;
  bool last_lost_ = false;
  int frame_ = 0;
  const std::vector<cv::Mat>* images_ = nullptr;  ///< the frame's images while jobs run
  bool refine_round_ = false;                     ///< the current round is a later round of the frame
  std::vector<double> job_segment_ms_, job_correspond_ms_, job_worker_cpu_ms_;  ///< per camera, this round
  ChainData motion_a_, motion_b_;
  class Workers;
  std::unique_ptr<Workers> workers_;  ///< threads - 1 worker threads (none for threads = 1); destroyed first
};

/// What `lctrack track` runs: a sequence, tracker options from its scenario
/// with the command line's overrides, the output and debug folders.
struct TrackRunOptions {
  SequenceOptions sequence;
  std::filesystem::path out_dir;                 ///< OUT/track.json is written (atomic)
  std::optional<ConstraintMode> constraints;     ///< overrides the scenario's mode
  std::optional<double> constraint_weight;       ///< overrides the scenario's w
  bool compare_hard = false;
  std::filesystem::path debug_dir;               ///< empty: no debug images
  /// Called after every frame with (frames done, frames total, time_ms of the frame).
  std::function<void(int, int, double)> progress;
  /// Applied to the options derived from the scenario, after the overrides (tests, benchmarks).
  std::function<void(TrackerOptions&)> adjust;
};

struct TrackRunSummary {
  StateFile track;               ///< what was written to track.json
  int frames = 0;
  int lost_frames = 0;
  double median_time_ms = 0.0;   ///< of time_ms (fps = 1000 / median)
  TrackTiming median_split;      ///< medians of each part, ms
  /// Median CPU time of a frame's tracking work, ms ("cpu_ms" in track.json):
  /// the tracking thread's plus that of the image-side jobs run on worker
  /// threads; llvmpipe's own render threads are not counted (with
  /// LP_NUM_THREADS=0 llvmpipe renders on the tracking thread and is).
  double median_cpu_ms = 0.0;
  double decode_ms_per_frame = 0.0;  ///< mean decode time of all cameras of a frame (worker threads)
};

/// Tracks a whole sequence and writes OUT/track.json (frames with the state
/// and the extras time_ms, iterations, solver_iterations, correspondences,
/// residual_px, silhouette_iou, lost, soft_hard_deg with compare_hard, and the
/// time split time_render_ms, time_segment_ms, time_correspond_ms,
/// time_solve_ms, time_undistort_ms, and cpu_ms: the CPU time of the same
/// work, TrackRunSummary::median_cpu_ms). Throws InputError on bad input.
TrackRunSummary track_sequence(const TrackRunOptions& options);

}  // namespace lct
