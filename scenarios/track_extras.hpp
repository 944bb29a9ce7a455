#pragma once
/// track.json's per-frame fields beyond the state (DESIGN.md "track.json"):
/// one struct and one set of key names, shared by the writer (the tracker)
/// and the reader (eval), so that a misspelt key cannot read as "absent".
/// Every field is optional on reading: a track.json of another tool, or of
/// an older lctrack, may lack some.
#include <optional>
#include <string>
#include <vector>

#include "scenarios/state_io.hpp"

namespace lct {

struct TrackFrameInfo {
  /// Wall-clock time of the frame's tracking work, undistortion included,
  /// decoding and debug output excluded, ms (fps = 1000 / median).
  std::optional<double> time_ms;
  std::optional<int> iterations;         ///< outer rounds with a usable solve
  std::optional<int> solver_iterations;  ///< LM iterations summed over them
  std::optional<std::vector<double>> correspondences;  ///< per camera, residuals of the last round
  std::optional<double> residual_px;     ///< rms image distance of the final correspondences (NaN: none)
  std::optional<std::vector<double>> silhouette_iou;   ///< per camera
  /// Per camera: mean unconfirmed gap of the solved model against the
  /// segmentation, px, and the limit above which the frame is lost.
  std::optional<std::vector<double>> silhouette_gap_px, gap_limit_px;
  /// Per camera (TrackResult::colour_contrast); absent until the colours of
  /// every camera were learned.
  std::optional<std::vector<double>> colour_contrast;
  std::optional<double> confidence;      ///< [0, 1]; lost exactly when < 0.5
  std::optional<bool> redetected;        ///< the prediction's track was lost, a re-detection hypothesis's was not
  std::optional<int> hypotheses;         ///< re-detection hypotheses scored (0: no re-detection ran)
  std::optional<int> candidates;         ///< of them, how many were tracked (TrackResult::candidates)
  /// Pyramid levels below the full size the frame's track went through
  /// first (0: the full size alone); the frame tracked again coarse to fine
  /// (lost or doubtful from its prediction); that retry's track kept; that
  /// retry confirmed the track it retried (TrackerOptions::retry_confirm_px).
  std::optional<int> coarse_levels;
  std::optional<bool> retried, retry_kept, retry_confirmed;
  std::optional<bool> lost;
  /// The last solve's termination (core termination_name: "converged",
  /// "max_iterations", "no_progress", "nothing_to_solve", "constraints_only",
  /// "rank_deficient", "non_finite").
  std::optional<std::string> termination;
  std::optional<double> soft_hard_deg;   ///< with --compare-hard
  std::optional<double> time_render_ms, time_segment_ms, time_correspond_ms, time_solve_ms, time_undistort_ms;
  std::optional<double> time_recover_ms;  ///< re-detection, its renders, rounds and solves included
  std::optional<double> cpu_recover_ms;   ///< its CPU time (part of cpu_ms)
  /// CPU time of the frame's tracking work, ms: all of it wherever it runs
  /// (the tracking thread with its undistortion, renders and solves, and
  /// the pool's workers), only the image decode excluded. llvmpipe's own
  /// render threads are outside the tracker's reach: measure with
  /// LP_NUM_THREADS=0, so that llvmpipe renders on the tracking thread.
  std::optional<double> cpu_ms;
};

/// Sets every present field of `info` in `extras` under its key.
void write_track_info(const TrackFrameInfo& info, FrameExtras* extras);
/// The fields of `extras` that have their key and type; others stay empty.
TrackFrameInfo read_track_info(const FrameExtras& extras);

}  // namespace lct
