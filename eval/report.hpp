#pragma once
/// The figures of a track against ground truth (report.json, "lctrack-report/1"
/// of DESIGN.md's contract), the CI gates over them, and the per-frame series
/// the plots draw. Everything is computed from the state files and the model:
/// the constraint deviation is recomputed from each frame's state (eq. 11),
/// never taken from the file.
///
/// Statistics rules (DESIGN.md): frame 0 is given (init.json), so it is left
/// out of every statistic; lost frames stay in and are also counted. Joint
/// errors are wrapped to (-180°, 180°]; absolute values enter rms and max.
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mechanism.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"
#include "eval/stats.hpp"

namespace lct::eval {

inline constexpr const char* kReportFormat = "lctrack-report/1";

struct RmsMax {
  double rms = 0.0;
  double max = 0.0;
};

/// Per-frame values of one track, frame 0 included (the plots show it; the
/// statistics skip it). Angles in degrees, lengths in mm.
struct FrameSeries {
  std::vector<int> index;                       ///< frame index of the file
  std::vector<std::vector<double>> joints;      ///< [frame][joint] estimate, deg (revolute) or mm (prismatic)
  std::vector<std::vector<double>> gt_joints;   ///< [frame][joint] ground truth (empty without gt)
  std::vector<std::vector<double>> joint_error; ///< [frame][joint] wrapped error, deg or mm (empty without gt)
  std::vector<std::array<double, 3>> base_mm;   ///< base position in the world, mm
  std::vector<std::array<double, 3>> gt_base_mm;
  std::vector<double> constraint_deviation_mm;  ///< recomputed from the state
  std::vector<bool> lost;
};

/// The figures of one track (report.json's top level, or its "compare").
struct TrackFigures {
  int frames = 0;            ///< frames in the track
  int evaluated_frames = 0;  ///< frames entering the statistics (all but frame 0)
  int lost_frames = 0;       ///< lost among the evaluated frames
  int recovered = 0;         ///< evaluated frames not lost right after a lost frame (frame 0 included)
  bool has_ground_truth = false;

  /// How honest the lost flag is (with ground truth and a revolute joint):
  /// among the evaluated frames, those whose largest revolute joint error
  /// exceeds kLossOffDeg and how many of them are flagged lost, and those
  /// within kLossGoodDeg and how many of them are flagged (false alarms).
  /// A frame whose truth lies out of every camera's view (evaluate_track's
  /// `in_view`) is one the track should flag whatever its error, as no
  /// image shows the object: it counts as off, never as within, and
  /// out_of_view_* say how many of the off frames are such. So is a frame
  /// in view of a track whose base never moved (fixed: its error is
  /// init.json's, and no frame can correct it) when that base is more than
  /// kLossOffBaseMm or kLossOffBaseDeg from the truth, whatever its joints:
  /// its state is wrong (a base fixed 1.5-2 cm off left crank3's joints
  /// within 2 deg while no image agreed with the model). A free base's
  /// error is an accuracy figure (base_*_error_*): the 320x240
  /// pantograph-plane gate's reaches 15.7 mm and 12.6 deg with its joints
  /// right. base_off_* count those among the off frames whose joints are
  /// within kLossOffDeg.
  struct LossDetection {
    int off_frames = 0, off_flagged = 0;
    int good_frames = 0, good_flagged = 0;
    int out_of_view_frames = 0, out_of_view_flagged = 0;
    int base_off_frames = 0, base_off_flagged = 0;
  };
  static constexpr double kLossOffDeg = 5.0;
  static constexpr double kLossGoodDeg = 2.0;
  /// A fixed base is exact in every sequence synth writes (init.json is
  /// the truth's frame 0); the base-off reproducers are 15-30 mm off. The
  /// rotation's is the joints' own kLossOffDeg.
  static constexpr double kLossOffBaseMm = 10.0;
  static constexpr double kLossOffBaseDeg = kLossOffDeg;
  std::optional<LossDetection> loss_detection;

  /// Over revolute joints (absent without gt or without revolute joints).
  std::optional<RmsMax> joint_angle_error_deg;
  /// The same over the evaluated frames the track did not flag lost (absent
  /// when every one is lost): how well it tracks where it claims to.
  std::optional<RmsMax> tracked_joint_angle_error_deg;
  std::vector<std::pair<std::string, RmsMax>> joint_angle_per_joint_deg;  ///< in the model's joint order
  /// Over prismatic joints (absent without gt or without prismatic joints).
  std::optional<RmsMax> joint_offset_error_mm;
  std::vector<std::pair<std::string, RmsMax>> joint_offset_per_joint_mm;  ///< in the model's joint order
  std::optional<RmsMax> base_rotation_error_deg;
  std::optional<RmsMax> base_translation_error_mm;
  std::array<double, 3> base_translation_axis_rms_mm{0, 0, 0};  ///< world x, y, z
  /// |n · (t_est − t_gt)| with gt, |n · (t_est − p_plane)| without.
  std::optional<Stats> ground_plane_deviation_mm;
  Stats constraint_deviation_mm;  ///< over the per-frame maxima
  std::optional<double> soft_hard_max_deg;
  std::optional<Stats> timing_ms;
  std::optional<Stats> silhouette_iou;
  std::optional<Stats> confidence;  ///< the tracker's per-frame confidence (lost below 0.5)
  std::optional<Stats> residual_px;
  std::optional<Stats> correspondences;  ///< per frame, summed over cameras
  /// Frames by the termination of their last solve (track.json "termination").
  std::map<std::string, int> terminations;

  FrameSeries series;
};

/// Checks that a state file belongs to `mechanism` (joint and link names, in
/// order). Throws InputError naming `path` and the field.
void check_state_matches(const Mechanism& mechanism, const StateFile& file, const std::filesystem::path& path);

/// Checks that `track` and `reference` describe the same mechanism and frames
/// (mechanism, joints, links, frame count and indices). Throws InputError
/// naming `track_path`, the field and what `reference_path` has.
void check_same_frames(const StateFile& track, const std::filesystem::path& track_path, const StateFile& reference,
                       const std::filesystem::path& reference_path);

/// Computes the figures of `track` against `gt` (nullptr: no ground truth).
/// The files must already match (check_state_matches / check_same_frames).
/// `in_view` (ground_truth_in_view, one per frame; nullptr: every frame in
/// view) sorts the lost flag's frames (TrackFigures::LossDetection).
TrackFigures evaluate_track(const Mechanism& mechanism, const StateFile& track, const StateFile* gt,
                            const std::optional<GroundPlane>& ground_plane,
                            const std::vector<bool>* in_view = nullptr);

/// One gate: a figure against its threshold from the scenario.
struct GateCheck {
  std::string figure;     ///< the report.json figure, e.g. "joint_angle_error_deg.rms"
  std::string threshold;  ///< the scenario's gate key, e.g. "joint_angle_rms_deg"
  bool at_least = false;  ///< true: value ≥ limit passes; false: value ≤ limit
  double limit = 0.0;
  std::optional<double> value;  ///< absent when not measured (a miss)
  std::string missing_why;      ///< why it was not measured
  bool pass = false;
};

struct Report {
  TrackFigures track;
  std::optional<TrackFigures> compare;
  /// compare's mean constraint deviation over the track's (fig. 4: off / soft);
  /// +inf when the track's is exactly 0 and compare's is not.
  std::optional<double> off_soft_ratio;
  std::vector<GateCheck> gates;  ///< filled by check_gates
  bool gated = false;
  /// How fast the truth moves in the images (with a scenario and gt.json):
  /// per frame from frame 1, the largest shift between frames f−1 and f of
  /// a tracked link's mesh vertex projected into any camera, px. The
  /// silhouette's contour moves at most this much (about this much where a
  /// link turns: its outermost vertices are on the contour).
  std::optional<Stats> motion_px;
};

/// Report::motion_px's per-frame values (frame 0 excluded), from the
/// scenario's cameras, link meshes and roles and gt.json's T_world_link.
std::vector<double> ground_truth_motion_px(const Scenario& scenario, const StateFile& gt);

/// Per frame of gt.json: whether the truth is in view, i.e. a tracked
/// link's mesh vertex (the same strided vertices as ground_truth_motion_px)
/// lies in front of a camera and projects into its image through the ideal
/// pinhole (the undistorted image the tracker works on; the lens distortion
/// synth applies is left out, so near the border of a strongly distorted
/// view the verdict is the undistorted image's). Occluders are not
/// considered: a frame behind a hand is in view. Between vertices nothing is
/// tested: a coarse mesh's face crossing the image with every vertex
/// outside counts as out of view.
std::vector<bool> ground_truth_in_view(const Scenario& scenario, const StateFile& gt);

/// The off / soft ratio of the mean constraint deviations (see Report).
std::optional<double> deviation_ratio(const TrackFigures& soft, const TrackFigures& off);

/// Compares the report's figures with the thresholds; every threshold that is
/// set yields one check, a figure that is not measured misses.
std::vector<GateCheck> check_gates(const Report& report, const GateThresholds& gates);

/// report.json (format lctrack-report/1).
nlohmann::ordered_json report_to_json(const Report& report);

/// The one-screen summary printed by `lctrack eval` (with the gate table when gated).
std::string report_summary(const Report& report);

/// What `lctrack eval` runs.
struct EvalOptions {
  std::filesystem::path sequence;  ///< sequence directory (scenario.json, optional gt.json)
  std::filesystem::path track;     ///< track.json
  std::filesystem::path compare;   ///< second track (e.g. --constraints off); empty: none
  std::filesystem::path model;     ///< mechanism or scenario file; empty: SEQUENCE/scenario.json
};

/// Inputs read and validated for an evaluation.
struct EvalInputs {
  bool has_scenario = false;  ///< SEQUENCE/scenario.json exists
  Scenario scenario;          ///< SEQUENCE/scenario.json (gates, ground plane)
  Mechanism mechanism;
  StateFile track;
  std::optional<StateFile> gt;
  std::optional<StateFile> compare;
};

/// Checks the sequence's manifests (check_sequence_complete: a synth run
/// unfinished or altered since is refused), reads its scenario, the model,
/// gt.json when present, the track and the compare track, and checks that
/// they agree. Throws InputError naming the file and field on any mismatch.
EvalInputs load_eval_inputs(const EvalOptions& options);

/// The report of loaded inputs. With `gate`, also checks the scenario's
/// gate thresholds (Report::gated, Report::gates).
Report make_report(const EvalInputs& inputs, bool gate = false);

/// Writes report.json atomically.
void write_report(const Report& report, const std::filesystem::path& path);

}  // namespace lct::eval
