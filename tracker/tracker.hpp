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

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/camera.hpp"
#include "core/mechanism.hpp"
#include "core/pose_solver.hpp"
#include "render/renderer.hpp"
#include "core/mesh.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"
#include "scenarios/tracker_options.hpp"
#include "tracker/colour_model.hpp"
#include "tracker/modality.hpp"
#include "tracker/sequence.hpp"

namespace lct {

// TrackerOptions, the one options tree (solver, modalities, rounds,
// segmentation, correspondences): scenarios/tracker_options.hpp.

/// Time split of one frame, ms.
struct TrackTiming {
  /// segment_ms and correspond_ms are summed over the cameras and
  /// modalities (ObserveTiming), whose jobs run in parallel
  /// (TrackerOptions::threads): the split may exceed total_ms.
  double undistort_ms = 0.0, render_ms = 0.0, segment_ms = 0.0, correspond_ms = 0.0, solve_ms = 0.0;
  double recover_ms = 0.0;  ///< re-detection after a lost prediction (its renders, rounds and solves included)
  double recover_cpu_ms = 0.0;  ///< its CPU time, on the tracking thread and the workers
  double total_ms = 0.0;  ///< the whole tracking work of the frame (time_ms)
  double worker_cpu_ms = 0.0;  ///< CPU time of the image-side jobs run on worker threads (not the tracking thread)

  /// Adds another track's work of the same frame (render, segment,
  /// correspond, solve, worker CPU; the frame-level fields are set once).
  TrackTiming& operator+=(const TrackTiming& o) {
    render_ms += o.render_ms, segment_ms += o.segment_ms, correspond_ms += o.correspond_ms;
    solve_ms += o.solve_ms, worker_cpu_ms += o.worker_cpu_ms;
    return *this;
  }
};

/// Result of one frame (track.json's TrackFrameInfo, scenarios/track_extras.hpp).
struct TrackResult {
  State state;
  int iterations = 0;                 ///< outer iterations with a usable solve (coarse levels' included)
  int solver_iterations = 0;          ///< LM iterations summed over them
  std::vector<int> correspondences;   ///< per camera, residuals of the last round (every modality)
  double residual_px = 0.0;           ///< rms image distance of the final correspondences after the solve
  std::vector<double> silhouette_iou; ///< per camera: the lowest IoU of the modalities (CameraAgreement::iou)
  std::vector<double> silhouette_gap_px; ///< per camera: the largest unconfirmed gap of the modalities, px
  std::vector<double> gap_limit_px;   ///< per camera: the gap above which the frame is lost (TrackerOptions lost_gap_*)
  /// Per camera: mean P(object | colour) inside the solved silhouette minus
  /// around it, with the colours learned on confident frames (ColourModel);
  /// NaN before any was learned. The frame is lost below lost_contrast_ratio
  /// × the median over the baseline frames.
  std::vector<double> colour_contrast;
  /// In [0, 1]: 1 / (1 + (gap / limit)²) of the worst camera, capped at
  /// 0.5 · IoU / lost_iou when the IoU is below lost_iou, and 0 when no
  /// round solved, a round had no residuals or a camera was not observed.
  /// lost is exactly confidence < 0.5.
  double confidence = 0.0;
  bool lost = false;
  /// The frame's track from the prediction was lost, and re-detection
  /// (Tracker::set_assembly) found a confident state instead; on frame 0,
  /// the init search did.
  bool redetected = false;
  /// Coarse-to-fine: the pyramid levels below the full size that the
  /// frame's track went through first (0: the full size alone), and
  /// whether the frame was tracked again coarse to fine (its track from the
  /// prediction lost, or doubtful: TrackerOptions::retry_gap_floor_px;
  /// frame 0's from init.json lost; not for the gaps a retry confirmed:
  /// TrackerOptions::retry_confirm_px) and that retry's track kept (it was
  /// the more confident), and whether that retry confirmed the track it
  /// retried.
  int coarse_levels = 0;
  bool retried = false;
  bool retry_kept = false;
  bool retry_confirmed = false;
  int hypotheses = 0;  ///< re-detection hypotheses scored on this frame (0: none ran)
  /// Of them, how many were tracked (0 as well when the best one's colours
  /// said the object is not there: TrackerOptions::recovery).
  int candidates = 0;
  /// The last solve's termination (SolverSummary; kNothingToSolve when no
  /// round had anything to solve). When that solve was not usable the
  /// state is the previous round's (or, with no usable round, the previous
  /// frame's).
  TerminationType termination = TerminationType::kNothingToSolve;
  /// With compare_hard: max |θ_soft − θ_hard| over revolute joints; NaN when
  /// either solve was not usable.
  double soft_hard_deg = 0.0;
  TrackTiming timing;
};

class ThreadPool;

class Tracker {
 public:
  /// `link_meshes` one per link (empty for hidden links); `cameras` ideal
  /// pinholes of the (undistorted) images, all of one size; `options`
  /// validated (TrackerOptions::check(): parse_tracker_options does it).
  /// Throws InputError on an unknown modality name or a start state that
  /// does not fit the mechanism; std::logic_error on invalid options or
  /// mismatched sizes (programming errors).
  Tracker(const Mechanism& mechanism, const std::vector<TriMesh>& link_meshes,
          const std::vector<PinholeCamera>& cameras, const TrackerOptions& options, const State& init);
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  /// Tracks one frame from the undistorted images (one per camera, CV_8UC3,
  /// the cameras' size). Frame 0 (the first call) starts from init with the
  /// extra iterations; when that is lost it is tracked again coarse to
  /// fine, and then searched (TrackerOptions::init_search). A lost later
  /// frame is re-detected (TrackerOptions::recovery). A round whose solve is not usable
  /// (SolverSummary::usable) ends the frame with the previous round's state;
  /// a frame with no usable solve is lost and keeps the previous state.
  /// `depth`: none, or one per camera, each empty (no depth) or CV_32FC1
  /// camera Z in metres registered to that camera's undistorted image (0 =
  /// no measurement), for the depth modality.
  TrackResult track(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& depth = {});

  /// The mechanism's assembly, for the two searches over its driving
  /// joints. Re-detection after a lost frame (TrackerOptions::recovery) and
  /// frame 0's search (TrackerOptions::init_search) sample the driving
  /// joints (a revolute joint without limits over the full turn, from the
  /// last confident value or init's; a limited one over its range; an
  /// unlimited prismatic joint stays), assemble the other joints, keep the
  /// base (the last confident pose when it is free; init's on frame 0),
  /// score every hypothesis by how well the colours inside and around its
  /// silhouette match the object and background colours learned on
  /// confident frames (ColourModel; before any are learned, by how well its
  /// silhouette alone splits the colours: ColourModel::separation), and
  /// track the frame again from the best recovery_candidates with the
  /// rounds of frame 0. The most confident of these and the prediction's
  /// track is the frame's result. Without this call neither search runs.
  void set_assembly(const AssemblySpec& assembly);

  /// Frame 0's start from an init that may lack joint values (call after
  /// set_assembly, before the first frame): the known values are kept;
  /// when every driving joint is known the others are assembled, otherwise
  /// frame 0 searches the driving joints (TrackerOptions::init_search).
  /// Throws InputError when a missing value cannot be found that way
  /// (init_search off, no assembly, an unlimited prismatic driving joint)
  /// or the given values do not assemble.
  void start_from(const InitialState& init);

  /// After track(), the modalities hold the observations of the returned
  /// state's track (debug output), even when re-detection tried others
  /// after it (one more track of the frame then). Off by default.
  void keep_observations_of_result(bool keep) { keep_observations_ = keep; }

  const TrackerOptions& options() const { return options_; }
  const Mechanism& mechanism() const { return mechanism_; }
  const std::vector<PinholeCamera>& cameras() const { return cameras_; }
  /// The modality registered under `name`, or null when not in use.
  const Modality* modality(const std::string& name) const;

 private:
  /// One track of the frame from `start`: `rounds` outer rounds, then the
  /// agreement and confidence. gross: lost beyond the gap rule.
  struct Attempt {
    TrackResult result;
    bool gross = false;
    /// Lost, or some camera's gap above its retry limit: the relative limit
    /// with retry_gap_floor_px as the floor, or retry_confirmed_ratio × the
    /// camera's confirmed gap when above it.
    bool doubtful = false;
    /// Per camera: its gap above the relative limit with retry_gap_floor_px
    /// as the floor (the retry limit, whatever the confirmed gap).
    std::vector<char> over_retry_limit;
    State start;     ///< where it started
    int rounds = 0;  ///< with how many rounds at most
    bool coarse = false;  ///< the pyramid's coarse levels first
    bool predicted = false;  ///< the start is the frame's prediction (not frame 0, not a search's hypothesis)
    bool retry = false;      ///< the frame's coarse-to-fine retry (TrackResult::retried)
  };
  /// With `coarse`, the coarse levels' rounds (coarse_rounds each from the
  /// prediction, pyramid_rounds from far; coarsest first, leaving out the
  /// levels the model is too thin for: coarsest_level) move the start
  /// before the full-size rounds.
  /// `predicted`: the start is the frame's prediction, so the full-size
  /// rounds start near (CameraView::near).
  Attempt attempt(const std::vector<cv::Mat>& images, const State& start, int rounds, bool coarse, bool predicted);
  /// One level of the image pyramid (level 0: the images as they are).
  struct Level {
    std::vector<PinholeCamera> cameras;  ///< scaled to the level's size
    TrackerOptions options;              ///< px options scaled to it (the modalities point here)
    std::vector<std::unique_ptr<Modality>> modalities;
    std::vector<cv::Mat> images;         ///< this frame's images at the level (coarse levels)
    int images_frame = -1;               ///< the frame `images` are of
  };
  /// What the render-observe-solve rounds of one level did.
  struct Rounds {
    State state;             ///< the last usable solve's (or the start)
    State last_start;        ///< the last solve's start
    bool solved = false;     ///< some round gave a usable solve
    bool converged = false;  ///< the last solve moved the model by at most convergence_px
    bool any_rows = false;   ///< the last round had residuals
    int iterations = 0, solver_iterations = 0;
    TerminationType termination = TerminationType::kNothingToSolve;
    std::vector<char> observed;  ///< per camera: some modality observed it in the last round
  };
  /// `near`: the start is the frame's prediction (CameraView::near).
  /// `extrapolate`: the rounds are extrapolated (extrapolate_rounds,
  /// TrackerOptions::extrapolation_max_ratio).
  Rounds run_rounds(Level& level, const std::vector<cv::Mat>& images, const State& start, int rounds,
                    TrackTiming* timing, bool near, bool extrapolate);
  /// The frame's images at a coarse level (resized once per frame).
  const std::vector<cv::Mat>& level_images(Level& level, const std::vector<cv::Mat>& images);
  /// This frame's depth at the level: level 0's, none at the coarse levels
  /// (null, as when the frame has none).
  const std::vector<cv::Mat>* level_depth(const Level& level) const;
  /// The search's grid (recover): values per driving joint, and the step
  /// between two values of driving joint `joint` (infinite when it is not
  /// searched).
  int search_values_per_joint() const;
  double search_step(int joint) const;
  /// The search over the driving joints (set_assembly) after
  /// `from_prediction` was lost (or on frame 0): candidates until one is
  /// confident, or every one when try_all. *holds_best: in, whether the
  /// modalities hold from_prediction's observations; out, the result's.
  Attempt recover(const std::vector<cv::Mat>& images, Attempt from_prediction, bool try_all, bool* holds_best);
  /// A lost attempt with nothing solved at the current state (frame 0 with
  /// no start to track from).
  Attempt unsolved_attempt() const;
  /// Colour score of `state` summed over the cameras (−1 for a camera that
  /// does not see it), on the coarse views.
  double hypothesis_score(const State& state);
  /// The cameras and images kCoarseFactor times smaller, for hypothesis_score.
  void make_coarse_views(const std::vector<cv::Mat>& images);
  /// Renders `camera`'s link ids at `state` over its projected ROI (*roi)
  /// into renders_ and returns the tracked links' mask (hyp_mask_); null
  /// when the model is out of that camera's view.
  const cv::Mat* render_tracked_mask(int camera, const State& state, cv::Rect* roi);
  /// The tracked model's mean width in full-size px at `state`: the
  /// mask_mean_width_px of its silhouette in each camera that sees it (a
  /// bar w px wide: about w), the widest; 0 when no camera sees it.
  /// Renders each camera's link ids (into renders_).
  double silhouette_width_px(const State& state);
  /// The coarsest pyramid level at which the model at `state` is still
  /// resolved: its silhouette_width_px, 2^l times smaller, at least
  /// TrackerOptions::pyramid_min_width_px. 0: none of the coarse levels.
  int coarsest_level(const State& state);
  /// The tracked links' mask of a link-id image, into hyp_mask_.
  const cv::Mat& tracked_mask(const cv::Mat& ids);
  /// Blends the colours of a confident frame into colours_ (every
  /// kColourEvery confident frames).
  void learn_colours(const std::vector<cv::Mat>& images, const State& state);
  cv::Rect projected_roi(int camera, const State& state, bool* visible);
  cv::Rect projected_roi(const PinholeCamera& camera, const State& state, int margin_px, bool* visible);
  /// Renders camera `camera` (as `pinhole`: itself or a pyramid level of it) at `state` in `roi` with `needs` into
  /// renders_ (every link). When there is a static occluder and
  /// needs.tracked_ids, tracked_renders_ gets the tracked links' ids alone
  /// in `roi`: cropped from this frame's cached render of them (made once
  /// per frame over the first ROI plus a margin — every round on frame 0,
  /// which refines a rough start — so the occluded mask lags the outer
  /// iterations by at most their motion) or re-rendered when roi leaves the
  /// cached region.
  void render_camera(const PinholeCamera& pinhole, int camera, const State& state, const cv::Rect& roi,
                     const RenderNeeds& needs);
  double residual_px(const State& state);
  /// Largest image displacement (px) of the ROI points between states a and
  /// b over the cameras (points behind a camera skipped).
  double max_motion_px(const std::vector<PinholeCamera>& cameras, const State& a, const State& b);
  State predict() const;
  /// Camera c's baseline gap: the lost_baseline_quantile of its ring, once
  /// it holds lost_baseline_min_frames frames (none before, or with no
  /// relative limit); 0 until then after a start that never fitted
  /// (start_unfit_), so that the limit is the floor.
  std::optional<double> gap_baseline(int camera);
  /// A camera's gap limit: lost_gap_px, or with a baseline the relative
  /// limit over it, never below floor_px (lost_gap_floor_px(c) for the
  /// flag, retry_gap_floor_px for the retry) nor above lost_gap_px.
  double gap_limit(const std::optional<double>& baseline, double floor_px) const;
  /// The lost flag's floor of camera c's relative limit, px: lost_gap_floor_mrad × its focal length.
  double lost_gap_floor_px(int camera) const;
  /// The index_of(n)-th smallest of the finite values among the first
  /// `count` of a baseline ring (n of them; none when n = 0), via gap_scratch_.
  template <class IndexOf>
  std::optional<double> baseline_value(const std::vector<double>& history, int count, IndexOf index_of);
  /// Camera c's baseline colour contrast: the median over the baseline
  /// frames (0: none yet).
  double contrast_baseline(int camera);

  Mechanism mechanism_;
  std::vector<PinholeCamera> cameras_;
  TrackerOptions options_;
  std::vector<Level> levels_;          ///< the pyramid, level 0 first (its modalities are the tracker's)
  RenderNeeds needs_;                  ///< union of the modalities' needs
  render::Renderer renderer_;          ///< every link
  bool has_occluders_ = false;
  PoseSolver solver_;
  PoseSolver hard_solver_;
  ChainData chain_;
  std::vector<std::vector<Vec3>> roi_points_;  ///< per link: mesh vertices (subsampled) for the ROI, link frame
  std::vector<render::RenderOutput> renders_, tracked_renders_, tracked_cache_;
  std::vector<int> tracked_cache_frame_;  ///< frame of each camera's tracked_cache_ (-1: none)
  VecX round_step_[2];                    ///< run_rounds' last two solve steps (extrapolate_rounds)
  State round_solved_;                    ///< run_rounds' solved state before an extrapolation
  std::vector<Correspondence> rows_;      ///< point-on-ray rows of the round, every modality and camera
  std::vector<ResidualBlock*> blocks_;    ///< the round's blocks: rows_ first, then the modalities'
  PointOnRayBlock ray_block_;
  State current_, previous_;
  bool has_previous_ = false;
  bool last_gross_ = false;  ///< the last frame was lost beyond the gap rule
  /// How far the last frame's track moved the model from its prediction,
  /// px (max_motion_px): the prediction's error, which the next frame's
  /// likely shares (an acceleration, a reversal).
  double last_surprise_px_ = 0.0;
  /// Per camera, the largest gap above its retry limit of the tracks that
  /// retries confirmed in the current run (TrackerOptions::retry_confirm_px),
  /// px; 0: none. A camera's is cleared by a frame whose track from the
  /// prediction is under that camera's retry limit, and every camera's by a
  /// lost or re-detected frame.
  std::vector<double> confirmed_gap_px_;
  /// Per camera, the gaps of the last lost_baseline_frames frames not lost
  /// (a ring: gap_count_ of them, the next written at gap_next_).
  std::vector<std::vector<double>> gap_history_;
  std::vector<int> gap_count_, gap_next_;
  std::vector<double> gap_scratch_;  ///< baseline_value's copy of a ring
  std::vector<std::vector<double>> contrast_history_;  ///< per camera, beside gap_history_ (NaN: none)
  // The searches (set_assembly).
  bool recovery_ = false;
  bool search_at_start_ = false;  ///< frame 0 lacks a driving joint's value (start_from)
  /// Frame 0 was lost after a search that scored hypotheses, with the base
  /// fixed and a confidence > 0: no state fits the start (gap_baseline).
  bool start_unfit_ = false;
  std::vector<bool> start_known_;  ///< per joint: init.json gave its value (start_from)
  bool has_confident_ = false;     ///< some frame was not lost (last_confident_ is set)
  bool keep_observations_ = false;
  bool fresh_tracked_cache_ = false;  ///< re-detection's attempts: render the tracked links every round
  AssemblySpec assembly_;
  std::vector<ColourModel> colours_;  ///< per camera
  int confident_frames_ = 0;          ///< confident frames since the colours were last learned
  State last_confident_;              ///< the last frame not lost
  cv::Mat hyp_mask_;
  std::vector<PinholeCamera> coarse_cameras_;
  std::vector<cv::Mat> coarse_images_;
  render::RenderOutput coarse_render_;
  /// hypothesis_score's renderer, made on its first use, and its meshes:
  /// the links' clustered to a pixel of the coarse views at the start
  /// state's distance (render/mesh_simplify.hpp).
  std::unique_ptr<render::Renderer> coarse_renderer_;
  std::vector<render::LinkModel> coarse_links_;
  /// hypothesis_score of the state the colours were last learned on (0:
  /// none yet); re-detection's colour gate is relative to it.
  double confident_score_ = 0.0;
  int frame_ = 0;
  /// The depth given to the running track() (null: none); level 0's.
  const std::vector<cv::Mat>* depth_ = nullptr;
  ChainData motion_a_, motion_b_;
  std::unique_ptr<ThreadPool> pool_;  ///< threads - 1 workers (the tracking thread takes jobs too); destroyed first
};

/// What `lctrack track` runs: a sequence, tracker options from its scenario
/// with the command line's overrides, the output and debug folders.
struct TrackRunOptions {
  SequenceOptions sequence;
  std::filesystem::path out_dir;                 ///< OUT/track.json is written (atomic)
  /// A "tracker" object (scenarios/tracker_options.hpp keys) read over the
  /// scenario's tracker options, e.g. the command line's flags; errors name
  /// `overrides_source` and the JSON path.
  nlohmann::json overrides = nlohmann::json::object();
  std::string overrides_source = "command line";
  /// Applied to the scenario's options before the overrides (with_profile);
  /// its name is written in track.json.
  TrackProfile profile = TrackProfile::kPaper;
  std::filesystem::path debug_dir;               ///< empty: no debug images
  /// Called after every frame with (frames done, frames total, time_ms of the frame).
  std::function<void(int, int, double)> progress;
  /// Called before the first frame with each warning of the model files
  /// (unknown keys with their JSON paths, a suspicious lens).
  std::function<void(const std::string&)> warning;
};

struct TrackRunSummary {
  StateFile track;               ///< what was written to track.json
  int frames = 0;
  int lost_frames = 0;
  /// Runs of lost frames that ended: frames tracked (not lost) right after a lost one.
  int recovered = 0;
  double median_time_ms = 0.0;   ///< of time_ms (fps = 1000 / median)
  TrackTiming median_split;      ///< medians of each part, ms
  /// CPU time of a frame's tracking work, ms ("cpu_ms" in track.json): all
  /// of it but the image decode, i.e. the tracking thread's (undistortion,
  /// rendering, solve, the jobs it takes) plus that of the image-side jobs
  /// run on the pool's workers. llvmpipe's own render threads are not
  /// counted: measure with LP_NUM_THREADS=0, where llvmpipe renders on the
  /// tracking thread (BENCHMARKS.md checks the sum against the process CPU).
  double median_cpu_ms = 0.0;
  double mean_cpu_ms = 0.0;
  double decode_ms_per_frame = 0.0;      ///< mean decode time of all cameras of a frame (worker threads)
  double decode_cpu_ms_per_frame = 0.0;  ///< its mean CPU time
  /// The modalities the track used (TrackerOptions::modalities less those
  /// whose images the sequence lacks).
  std::vector<std::string> modalities;
};

/// Tracks a whole sequence and writes OUT/track.json: per frame the state
/// and TrackFrameInfo (scenarios/track_extras.hpp: time_ms, iterations,
/// solver_iterations, correspondences, residual_px, silhouette_iou,
/// silhouette_gap_px, gap_limit_px, confidence, lost,
/// termination, soft_hard_deg with compare_hard, the time split and cpu_ms,
/// the CPU time of the same work, TrackRunSummary::median_cpu_ms). The
/// output directory is checked before the first frame. Throws InputError on
/// bad input.
TrackRunSummary track_sequence(const TrackRunOptions& options);

/// The tracker options `track_sequence` uses: the sequence's scenario
/// options under run.profile, with run.overrides read over them (errors name
/// run.overrides_source and the JSON path; an unknown key is an error).
/// The modalities follow the sequence: "depth" is left out without depth
/// images (an error when run.overrides lists it), and with them the paper
/// profile's default list gains "region" (silhouette, region, depth).
TrackerOptions tracker_options_for(const Sequence& sequence, const TrackRunOptions& run);

}  // namespace lct
