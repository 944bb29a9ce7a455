#pragma once
/// The tracker's options: ONE tree, with the only copy of every default.
/// It is plain data so that the scenario reader can hold it (a scenario
/// file's "tracker" object is this tree, and synth writes it into every
/// sequence's scenario.json); the tracker's components (tracker/) take its
/// branches. Parsed once (scenarios/tracker_options.cpp, the one list of
/// JSON keys for reader and writer), validated once by check(), whose
/// errors name the option by its JSON key so that a message can say
/// "FILE: tracker.segmentation.window_px: expected an odd integer in [3, 4096], got 30".
/// The keys are documented in scenarios/README.md ("tracker").
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/pose_solver.hpp"

namespace lct {

/// When frame 0 searches the driving joints (TrackerOptions::init_search).
enum class InitSearch { kAuto, kAlways, kOff };

/// Level-set segmentation with a shape prior, eq. 8-9 of the reference paper
/// (tracker/segmentation.hpp). Defaults are for 8-bit colour images of a few
/// hundred px; units in each comment.
struct SegmentationOptions {
  double lambda = 0.05;            ///< shape-prior weight λ (eq. 9), nats / px² per pixel; the paper's value
  double nu = 0.5;                 ///< curvature (length) weight ν, nats·px
  int window_px = 31;              ///< side of the square window of the local Gaussians, px (odd)
  double heaviside_eps_px = 1.5;   ///< ε of the erf Heaviside, px
  /// Gradient-descent steps of eq. 9 in every outer round of a start from
  /// far (frame 0, the coarse levels, the searches' candidates) (the
  /// contour moves at most τ·δ(0)·max_log_ratio ≈ 2.4 px per step).
  int iterations = 20;
  /// Steps in the first round of a frame tracked from its prediction,
  /// ≥ 0; 0: `iterations`. The prediction (along the closed chains) starts
  /// the contour within a pixel or two on most frames. Measured (640×480
  /// piston, 200 frames, BENCHMARKS.md "Real time"): 12 instead of 20 cut
  /// the CPU by an eighth, crank rms 0.065 -> 0.067 deg.
  int near_iterations = 12;
  /// Steps in the later outer rounds of a frame tracked from its
  /// prediction, ≥ 0; 0: `iterations`. They start from the solved state of
  /// the round before (moved on by extrapolation_max_ratio when that is
  /// on), close to the answer. Starts from far take
  /// `iterations` in every round: with 4, a crank 90° off on frame 0 was
  /// held confident and wrong. Measured (640×480 piston, 200 frames,
  /// BENCHMARKS.md "Real time"): 4 steps keep the crank rms (0.075° vs
  /// 0.072°) at two thirds of the CPU. An object leaving the view is still
  /// reported lost: the colour rule (lost_contrast_ratio) catches what a
  /// contour held at its prior hides from the gap (tests/tracker "an object
  /// leaving the view").
  int refine_iterations = 4;
  double time_step = 0.8;          ///< explicit step τ of the descent (Φ in px per unit force)
  /// Re-estimate the local densities p1, p2 every N steps (the alternating
  /// scheme), and re-initialise Φ to a signed distance in the band every N
  /// steps (and after the last), in a start from far.
  int stats_every = 4;
  int reinit_every = 2;
  /// The same in the rounds of a frame tracked from its prediction. The
  /// window (window_px) is many times wider than the contour moves there,
  /// so the densities of the prior's regions hold for the whole descent
  /// (20: once per segmentation), and a step moves Φ = 0 by at most
  /// τ·δ(0)·max_log_ratio ≈ 2.4 px, inside the band for 4 steps. Measured
  /// (640×480 piston, BENCHMARKS.md "Real time"): 0.7× and 0.85× the CPU,
  /// the angles kept. In a start from far they are not kept: with 20 and 4
  /// there, frame 0's track from the fourbar's crank 30° off ended 46° off
  /// and confident, so no search ran.
  int near_stats_every = 20;
  int near_reinit_every = 4;
  double band_px = 5.0;            ///< half-width of the narrow band kept a signed distance around Φ = 0, px (≥ 3ε)
  double min_sigma = 4.0;          ///< floor of the local standard deviation, 8-bit grey levels
  double max_log_ratio = 8.0;      ///< clamp of |log p1 − log p2|, nats (bounds the explicit step)

  /// The first option out of range (key relative to this object), or nothing.
  std::optional<OptionError> check() const;
  /// True when check() finds nothing; otherwise false and *why (if not
  /// null) is "SegmentationOptions.<key> = <value>: expected ...".
  bool is_valid(std::string* why) const;
};

/// Contour correspondences, sect. 2.4 of the reference paper
/// (tracker/correspondences.hpp).
struct CorrespondenceOptions {
  double max_distance_px = 12.0;          ///< pairs farther apart than this are dropped, px
  int sample_stride_px = 2;               ///< model contour sampled at most once per stride×stride cell, px
  /// Weighting of the pairs by their image distance d (core's RobustLoss):
  /// kNone w = 1; kHuber w = 1 for d ≤ s, s / d beyond; kTukey w = (1 − (d/s)²)² for d < s, 0 beyond.
  RobustLoss robust = RobustLoss::kHuber;
  double robust_scale_px = 3.0;           ///< s of the robust weight, px

  std::optional<OptionError> check() const;
  /// As SegmentationOptions::is_valid, "CorrespondenceOptions.<key> ...".
  bool is_valid(std::string* why) const;
};

/// The depth modality (tracker/depth_modality.hpp): point-to-plane rows
/// between the rendered model's surface and the measured depth of the same
/// pixels (projective association), re-associated in every outer round.
struct DepthOptions {
  int stride_px = 4;               ///< the model's pixels are sampled once per stride×stride cell, px, ≥ 1
  /// Weight of the depth rows against the silhouette rows, ≥ 0. Each
  /// modality's squared rows are a mean (DESIGN.md "Constraint weight"), so
  /// this is the ratio of their totals, independent of the counts.
  double weight = 1.0;
  /// τ: weight of each pair's point-to-point rows (p − q) against its
  /// point-to-plane row, ≥ 0. A surface seen face-on does not fix where the
  /// model slides along it: in a solve without silhouettes a free base ran
  /// 17 m along the piston's face-on walls (tests/tracker "depth alone").
  /// The point rows hold that sliding near the round's start (p and q
  /// share a pixel, so they start on one ray); the silhouettes move it.
  double point_weight = 0.01;
  /// A measured point more than this in front of the model (along the
  /// camera's Z) is an occluder, not a residual, mm, > 0.
  double occlusion_mm = 10.0;
  /// A measured point more than this behind the model is something else
  /// (the background past the model's edge), mm, > 0.
  double max_distance_mm = 30.0;
  /// Model pixels whose surface is seen more obliquely than this are left
  /// out (depth sensors miss or smear them), degrees in (0, 90].
  double max_grazing_deg = 80.0;
  /// Weighting of the point-to-plane distance d (core's RobustLoss), as in
  /// CorrespondenceOptions.
  RobustLoss robust = RobustLoss::kHuber;
  double robust_scale_mm = 3.0;    ///< s of the robust weight, mm
  /// Also pair the model's contour with the depth image's silhouette (the
  /// pixels at the model's depth), as point-on-ray rows beside the colour
  /// silhouette's, and judge the solved model against that silhouette for
  /// the lost flag (tracker/depth_modality.hpp). Off by default: on the
  /// 640×480 pantograph-free (RESULTS.md "Depth") it takes the base rms from
  /// 0.65 to 0.51 mm (x, across the views, 0.61 -> 0.46 mm), but the joint
  /// rms from 0.135° to 0.152° and the CPU mean from +26 % to +55 % over
  /// silhouettes alone. Without its verdict, the contour rows made a
  /// coarse-to-fine retry of a lost frame end 10° off and be kept. Tracked
  /// links beside a static occluder at their depth (the piston in its
  /// housing) are left as the model has them: depth cannot tell them apart.
  bool contours = false;

  std::optional<OptionError> check() const;
  /// As SegmentationOptions::is_valid, "DepthOptions.<key> ...".
  bool is_valid(std::string* why) const;
};

/// The region modality (tracker/region_modality.hpp): the colour
/// histograms' posterior searched along short lines normal to the projected
/// model's contour (the correspondence lines of RBOT and M3T), each line's
/// most likely object-to-background step paired with its model contour
/// point as a point-on-ray row. No level set: the fast profile's image side.
struct RegionOptions {
  int stride_px = 4;               ///< the model's contour is sampled once per stride×stride cell, px, ≥ 1
  int line_px = 12;                ///< each line reaches this far inside and outside the model's contour, px, ≥ 2
  /// Weight of a kept frame's colours in the histograms (the blend of
  /// ColourModel::update), in (0, 1]: frame 0 learns from its start state,
  /// the first frame the tracker keeps and does not flag lost replaces
  /// that, then every 5th such frame is blended in (the tracker's own colour
  /// model's schedule).
  double learning_rate = 0.2;
  /// A line agrees with the model when its step lies within this of the
  /// model's contour, px, > 0: the fraction of lines that agree is the
  /// modality's verdict for the lost flag (CameraAgreement::iou), and its
  /// gap counts a step only beyond this.
  double agree_px = 2.0;
  /// Weighting of each line's offset (core's RobustLoss), as in
  /// CorrespondenceOptions.
  RobustLoss robust = RobustLoss::kHuber;
  double robust_scale_px = 2.0;    ///< s of the robust weight, px

  std::optional<OptionError> check() const;
  /// As SegmentationOptions::is_valid, "RegionOptions.<key> ...".
  bool is_valid(std::string* why) const;
};

/// The tracker's pose solve: core's SolverOptions with the tracker's own
/// defaults (10 LM iterations per solve instead of 50).
SolverOptions default_tracker_solver_options();

/// Every option of `lctrack track` (tracker/tracker.hpp). JSON keys equal
/// the member names, except the solver's (see tracker_options_json).
struct TrackerOptions {
  /// The chain solve (eq. 7 + 12): constraint mode (soft, the paper; hard;
  /// off), weight w, fix_base (hold the base pose, e.g. the piston's
  /// engine), LM iterations per solve and tolerances.
  SolverOptions solver = default_tracker_solver_options();
  /// Image modalities, by name, each adding residual blocks to the one
  /// chain solve of every outer round (tracker/modality.hpp); ≥ 1. A
  /// modality whose images a sequence lacks (depth without depthN/ folders)
  /// is left out of its track, so the default uses what the sequence has;
  /// with depth images the paper profile's default also has "region"
  /// (tracker_options_for, tracker/tracker.hpp).
  std::vector<std::string> modalities{"silhouette", "depth"};
  int outer_iterations = 5;       ///< at most this many render → observe → solve rounds per frame, ≥ 1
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
  /// Threads of the tracker's pool, ≥ 1: each camera's image side
  /// (segmentation and correspondences) runs as one job, the tracking
  /// thread (which also renders) takes jobs too. 2: the two cameras of a
  /// stereo rig in parallel.
  int threads = 2;
  /// Extrapolation over the outer rounds of a frame tracked from its
  /// prediction, not in a coarse-to-fine attempt of it: when a solve's step is ρ
  /// times the round before's (their largest image motion of a model point)
  /// in nearly the same direction, with 0.2 < ρ < this ratio, the state
  /// moves on by ρ / (1 − ρ) of it, the sum of the steps still to come if
  /// each keeps shrinking by ρ (tracker/round_extrapolation.hpp). In
  /// [0, 1); 0: none. Off by default: it helps where the rounds creep and
  /// 5 of them do not converge (the pantograph scenario turns it on with 4
  /// rounds: on its 640×480 pantograph-free, a0 rms 0.084 -> 0.061 deg, max
  /// 0.420 -> 0.155 deg, at 0.83× the CPU), but on the crank3 gate, whose
  /// rounds converge in 3, it took the rms from 0.374 to 0.410 deg
  /// (BENCHMARKS.md "Real time").
  double extrapolation_max_ratio = 0.0;
  int first_frame_extra_iterations = 10;  ///< outer rounds added on frame 0 (init.json only roughly right), ≥ 0
  bool constant_velocity = true;  ///< predict θ (and a free base) with the last frame-to-frame motion; false: start from the last state
  /// The lost flag and confidence (tracker/tracker.hpp TrackResult). A
  /// frame is lost when no round gave a usable solve or had residuals, when
  /// some camera was not observed, when some camera's silhouette IoU is
  /// below lost_iou, or when some camera's unconfirmed gap (the model's
  /// pixels the segmentation does not confirm per contour pixel) exceeds its
  /// limit: lost_gap_px, or, once lost_baseline_min_frames frames were kept,
  /// the smaller lost_gap_ratio × the camera's baseline (the
  /// lost_baseline_quantile of the gaps of the last lost_baseline_frames
  /// frames not lost: a low quantile, so that a run of poor frames that
  /// stayed under the limits does not raise it), though never below
  /// lost_gap_floor_mrad (as an angle: the gap of a track some degrees
  /// off grows with the focal length, in pixels). With the base fixed and
  /// a relative limit (lost_gap_ratio > 0), a frame 0 still lost after its
  /// search (with a confidence > 0: solved, and judged in every camera)
  /// leaves the frames after it judged by
  /// that floor until a baseline is set: nothing confirmed a higher gap
  /// level, and lost_gap_px passed a start that never fitted; a free base
  /// may still come in, at a gap above the floor (BENCHMARKS.md "A start
  /// that never fits"). Calibrated on the CI gates and the piston-swing
  /// preset (BENCHMARKS.md, "Lost flag").
  double lost_iou = 0.5;          ///< in [0, 1]
  double lost_gap_px = 0.8;       ///< absolute gap limit, px, > 0
  double lost_gap_ratio = 4.0;    ///< relative limit over the baseline, ≥ 1; 0: none
  /// The relative limit is never below this, mrad (× the camera's focal
  /// length, px: 0.2 px at the 320×240 presets' 300 px, 0.4 px at 640×480;
  /// never above lost_gap_px), > 0.
  double lost_gap_floor_mrad = 0.67;
  /// A frame tracked from its prediction is tracked again coarse to fine
  /// when lost, or when some camera's gap exceeds the relative limit with
  /// this floor (and the gap a retry confirmed: retry_confirm_px), px (the
  /// flag's floor before it was an angle: the retry keeps the more
  /// confident track, so it may be more eager than the flag), > 0.
  double retry_gap_floor_px = 0.2;
  /// A retry that ends within this many px (the tracked links' ROI points,
  /// as for convergence_px, in every camera) of the track it retried,
  /// neither of the two lost, confirms that track: its gaps are the model's
  /// own there (mesh defects, a distractor at the contour), not a miss, and
  /// retrying the next frames would find the same. A camera above its retry
  /// limit then makes a frame doubtful only beyond retry_confirmed_ratio ×
  /// the gap it had when confirmed, until a frame's track from the
  /// prediction is under that camera's retry limit again (every camera's
  /// confirmation ends with a lost or re-detected frame). px, ≥ 0; 0: no
  /// confirmation. Measured (BENCHMARKS.md "Retries that confirm the
  /// track"): on the 250-frame 640×480 pantograph-free with depth the
  /// retries of frames 172-178 ended 0.04-0.19 px from the tracks they
  /// retried, the swing's (piston-swing-fast) 3-9.6 px and the ones there
  /// that moved the pantograph's track closer (frames 101-102) 0.7-1.2 px.
  double retry_confirm_px = 0.5;
  /// See retry_confirm_px: how far a camera's gap may grow over its
  /// confirmed gap before a frame is doubtful again, ≥ 1. The confirmed
  /// pantograph's gaps grew 1.25× over the frames after (0.207 to 0.259 px)
  /// while tracked right; the swing's misses were 40-100× the gaps of the
  /// tracks their retries found.
  double retry_confirmed_ratio = 1.5;
  /// A frame is also lost when some camera's colour contrast (TrackResult)
  /// falls below this times its median over the baseline frames: the
  /// segmentation of a featureless region stays at its prior, so an object
  /// gone from the view leaves the gap at zero, but not the colours. In
  /// [0, 1); 0: no colour rule.
  double lost_contrast_ratio = 0.5;
  int lost_baseline_frames = 25;  ///< frames the baseline is taken over, ≥ 1
  double lost_baseline_quantile = 0.25;  ///< in [0, 1]
  int lost_baseline_min_frames = 1;  ///< kept frames before the relative limit applies (1: from frame 1, frame 0 the baseline), in [1, lost_baseline_frames]
  /// Coarse-to-fine: levels of an image pyramid below the images, each half
  /// the size of the one above (fewer when a level would be narrower than
  /// 64 px), ≥ 0. Their rounds (pyramid_rounds per level, coarsest first,
  /// each stopping once converged) run before the full-size rounds when
  /// frame 0's track from init.json is lost (frame 0 is then tracked again)
  /// and in the searches' candidate tracks: a level's pixels are 2^l times
  /// larger, so correspondences reach 2^l times as far (max_distance_px
  /// stays in the level's pixels), which a start far off needs. The local
  /// window and the ROI margin are scaled to the level, the margin never
  /// below max_distance_px + band_px. Also on fast frames and on a frame
  /// lost from its prediction (coarse_motion_px).
  /// Measured on the fast presets (scenarios/piston "piston-fast", from
  /// rest): at 64 deg per frame 2 levels left frame 1 and 13 more lost, 3
  /// tracked every frame (BENCHMARKS.md "Fast motion").
  int pyramid_levels = 3;
  /// A coarse level is used only while the tracked model, seen from the
  /// attempt's start, is at least this wide there: its silhouette's mean
  /// width (mask_mean_width_px: 2 · area / contour pixels; the widest
  /// camera) 2^l times smaller, px, ≥ 0; 0: every level. The default is
  /// 2 × the default segmentation.heaviside_eps_px (a constant: it does not
  /// follow ε): below that no pixel of a link lies wholly inside the
  /// Heaviside, and the level's rounds drag the model off. Measured
  /// (BENCHMARKS.md "Coarse levels the model is too thin for"): the 640×480
  /// pantograph-free is 17.8 px wide, 2.2 px at the eighth-size level. With
  /// that level none of the 10 coarse-to-fine retries of the 250-frame
  /// sequence with depth (default modalities) was kept (each ended less
  /// confident than the track it retried), without it 7 of 9 were; tracked
  /// coarse to fine on every frame, 10 of its first 11 frames were lost
  /// with it and none without. The width depends on the links' directions
  /// (mask_mean_width_px: a bar at 45° reads √2 times as wide).
  /// The 640×480 piston's 30-35 px keep all three levels, which its fast
  /// presets need.
  double pyramid_min_width_px = 3.0;
  /// Rounds per coarse level in a start from far (frame 0, the searches'
  /// candidates), ≥ 1. They stop once converged. More let a free base
  /// drift at the coarse levels: with 24 the pantograph-free search from
  /// the base alone ended 97 mm off (BENCHMARKS.md "Start from far").
  int pyramid_rounds = 4;
  /// Rounds per coarse level in a frame tracked coarse to fine from its
  /// prediction (coarse_motion_px), ≥ 1. Measured on piston-fast: at 64
  /// deg per frame from rest 8 rounds left frame 1 lost, 16 tracked it; at
  /// 66 deg (46 px) 16 left it lost, 24 track it.
  int coarse_rounds = 24;
  /// Fast motion: a frame after frame 0 is tracked coarse to fine from its
  /// (constant-velocity) prediction when the last frame's track ended more
  /// than this many pixels from its own prediction (some model point, the
  /// ROI points of the tracked links, in some camera): an acceleration or
  /// a reversal, which the next frame likely shares. Beyond about
  /// max_distance_px the full-size rounds cannot reach the answer. Any
  /// frame lost when tracked from its prediction at full size alone is
  /// tracked again coarse to fine, and the more confident track is kept
  /// (after frame 0, a lost retry never replaces a track lost by its gap alone): that
  /// catches a fast start (frame 1 has no velocity to predict with).
  /// px, ≥ 0; 0: only that retry. Measured: BENCHMARKS.md "Fast motion".
  double coarse_motion_px = 8.0;
  /// Frame 0's search for the driving joints (Tracker::set_assembly): the
  /// same sampling, scoring and candidate tracks as re-detection, scored by
  /// how well each hypothesis' silhouette separates the colours inside it
  /// from those around it (nothing is learned yet on frame 0).
  /// auto: when init.json lacks a driving joint's value (candidates until
  /// one is confident), or when frame 0's track from init.json is lost or
  /// moved a driving joint by more than half the search grid's step
  /// (every candidate, a confident one within a quarter turn of init.json's
  /// driving joints first: a symmetric mechanism's mirrored state fits as
  /// well; crank3 from 30 deg off ended 16 deg off and confident before the
  /// moved track was searched too); always: also after a confident track from init.json; off:
  /// never (an init.json without every driving joint's value is then an
  /// error). scenarios/README.md, "Start from far".
  InitSearch init_search = InitSearch::kAuto;
  /// Re-detection after a lost frame (Tracker::set_assembly): sample the
  /// driving joints into about recovery_hypotheses assembled states (a grid,
  /// the same count per driving joint), score them by colour, and track the
  /// frame again from the best recovery_candidates. With a fixed base, none
  /// is tracked when even the best one scores below lost_contrast_ratio
  /// times what the last confident state scores the same way (the object is
  /// out of view or covered): such a frame costs the scoring alone.
  /// Off by default: behind the unmodelled hand of the 640×480
  /// pantograph-plane the gap flags good frames lost, and re-detection then
  /// replaced right states by wrong confident ones (BENCHMARKS.md).
  bool recovery = false;
  int recovery_hypotheses = 36;   ///< ≥ 1 (at least 2 values of each sampled driving joint are tried)
  int recovery_candidates = 2;    ///< ≥ 1
  bool compare_hard = false;      ///< also solve the final correspondences in hard mode (soft_hard_deg)
  int roi_margin_px = 24;         ///< margin of the render / segmentation ROI around the projected model, px, ≥ 0
  SegmentationOptions segmentation;        ///< the silhouette modality's level set (eq. 8-9)
  CorrespondenceOptions correspondences;   ///< the silhouette modality's contour pairs (sect. 2.4)
  DepthOptions depth;                      ///< the depth modality
  RegionOptions region;                    ///< the region modality (the fast profile)

  /// The first option out of range, keyed by its JSON path below "tracker".
  std::optional<OptionError> check() const;
};

/// The named settings of `lctrack track --profile` (README, "Profiles").
enum class TrackProfile {
  kPaper,  ///< the reference paper's image side: level-set silhouettes (the options as given)
  kFast    ///< correspondence lines on colour histograms (the region modality), no level set
};
std::optional<TrackProfile> track_profile_from_name(const std::string& name);
const char* track_profile_name(TrackProfile profile);
/// The profiles' names for an error's "expected ...": `"paper" or "fast"`.
std::string track_profile_choices();
/// `options` under `profile`: kPaper leaves them as they are; kFast puts the
/// region modality where the silhouette one is listed, keeping the others
/// (depth), and turns off extrapolation_max_ratio; every other option stays.
TrackerOptions with_profile(TrackerOptions options, TrackProfile profile);

/// What an unknown key is: a warning (a file, which may come from a newer
/// lctrack) or an error (a command line, where it is a typo).
enum class UnknownKeys { kWarn, kReject };

/// Reads a "tracker" object at JSON path `path` of `file` over `base` (keys
/// absent from `j` keep base's value) and validates the result. Unknown keys
/// are appended to *warnings (when not null) with their JSON paths, or
/// rejected. Throws InputError "FILE: PATH.KEY: expected ..." for a wrong
/// type or a value out of range.
TrackerOptions parse_tracker_options(const nlohmann::json& j, const std::string& file, const std::string& path,
                                     const TrackerOptions& base = TrackerOptions(),
                                     std::vector<std::string>* warnings = nullptr,
                                     UnknownKeys unknown = UnknownKeys::kWarn);

/// The tree as a "tracker" object with every key (the inverse of parse_tracker_options).
nlohmann::ordered_json tracker_options_json(const TrackerOptions& options);

/// "none" / "huber" / "tukey"; nullopt otherwise.
std::optional<RobustLoss> robust_loss_from_name(const std::string& name);
const char* robust_loss_name(RobustLoss loss);
/// "soft" / "hard" / "off" (scenario files and `track --constraints`); nullopt otherwise.
std::optional<ConstraintMode> constraint_mode_from_name(const std::string& name);
const char* constraint_mode_name(ConstraintMode mode);
/// "auto" / "always" / "off"; nullopt otherwise.
std::optional<InitSearch> init_search_from_name(const std::string& name);
const char* init_search_name(InitSearch search);

}  // namespace lct
