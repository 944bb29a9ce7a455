#pragma once
/// Image modalities of the tracker: each turns what one camera sees into
/// residuals of the ONE chain solve of every outer round (eq. 7 + 12 of the
/// reference paper), beside the mechanism's point-on-line constraint rows,
/// which the solver adds itself (soft / hard / off).
///
/// Per frame and outer round the tracker (tracker.hpp)
///  1. renders the model at the round's start state once per camera, drawing
///     the union of what the modalities need (RenderNeeds), in a region of
///     interest around the projected model;
///  2. calls prepare() on the tracking thread (it owns the GL context);
///  3. runs observe() of every camera as one job on its thread pool, the
///     cameras in parallel (a modality keeps one scratch per camera);
///  4. collects add_residuals() of every camera and solves;
///  5. after the frame's last round asks each camera's agreement() at the
///     solved state for the lost flag.
/// A residual is either a point-on-ray row (core Correspondence, eq. 5-7;
/// the rows of all modalities and cameras are scaled together by 1/N) or a
/// ResidualBlock (per-link normal equations or plain rows, re-evaluated at
/// every state the solver tries).
///
/// The vocabulary follows M3T (Modality / Optimizer / Tracker). A new
/// modality is one class registered under a name (register_modality) and
/// listed in TrackerOptions::modalities.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.hpp"
#include "core/kinematics.hpp"
#include "core/mechanism.hpp"
#include "core/pose_solver.hpp"
#include "render/renderer.hpp"
#include "scenarios/tracker_options.hpp"

namespace lct {

/// The buffers a modality needs from the render of the model.
struct RenderNeeds {
  bool ids = false;          ///< link ids of every link (static occluders included)
  bool points = false;       ///< link-local surface points
  bool depth = false;        ///< camera-frame depth, m
  bool normals = false;      ///< camera-frame normals
  /// A second render of the tracked links alone (where a static occluder
  /// hides them); made only when the mechanism has a static occluder.
  bool tracked_ids = false;
  /// The surface points or the depth, whichever another modality has
  /// rendered (the depth modality back-projects the depth when there are no
  /// points); resolved() turns it into depth when nobody asks for points.
  bool points_or_depth = false;

  RenderNeeds& operator|=(const RenderNeeds& o) {
    ids |= o.ids, points |= o.points, depth |= o.depth, normals |= o.normals, tracked_ids |= o.tracked_ids;
    points_or_depth |= o.points_or_depth;
    return *this;
  }
  /// The buffers to render for these needs, all modalities' together.
  RenderNeeds resolved() const {
    RenderNeeds r = *this;
    if (r.points_or_depth && !r.points) r.depth = true;
    r.points_or_depth = false;
    return r;
  }
  bool any() const { return ids || points || depth || normals || points_or_depth; }
};

/// What one camera shows a modality in one outer round.
struct CameraView {
  int camera = 0;
  const PinholeCamera* pinhole = nullptr;       ///< ideal pinhole of the undistorted image
  const cv::Mat* image = nullptr;               ///< undistorted colour, CV_8UC3, full image
  const render::RenderOutput* render = nullptr; ///< the model at the round's start state, buffers of `roi`
  /// The tracked links alone in the same ROI (ids); empty ids when the
  /// mechanism has no static occluder or no modality asked for it.
  const render::RenderOutput* tracked = nullptr;
  int round = 0;                                ///< outer round of the frame, 0 first
  int frame = 0;                                ///< frames tracked before this one
  /// A round of a track that started from the frame's prediction: it
  /// starts near the answer, so a modality may do less work
  /// (SegmentationOptions::near_iterations in the first round,
  /// refine_iterations in the later ones). False in every round of a start
  /// from far (frame 0, the coarse levels, the searches' candidates).
  bool near = false;
  /// The camera's measured depth, registered to `image` (the same ideal
  /// pinhole, this level's size): CV_32FC1 camera Z in metres, 0 = no
  /// measurement. Null when the sequence has no depth for this camera.
  const cv::Mat* depth = nullptr;
  /// The link poses of the round's start state (the render's); valid
  /// during prepare() only.
  const std::vector<SE3>* T_world_link = nullptr;
};

/// The residuals of one solve. Rows of every modality and camera go into the
/// same system.
struct SolveInput {
  std::vector<Correspondence>* point_on_ray = nullptr;  ///< eq. 7 rows, scaled together by 1/N
  std::vector<ResidualBlock*>* blocks = nullptr;        ///< further blocks (owned by their modality)
};

/// Renders the model at the frame's solved state in camera `camera` and
/// `roi` (ids only), for agreement(); valid until the next call.
using FinalRender = std::function<const render::RenderOutput&(int camera, const cv::Rect& roi)>;

/// A modality's verdict on one camera at the frame's solved state (the
/// lost flag's evidence). Each term is in [0, 1], 1 = full agreement.
struct CameraAgreement {
  /// IoU of the solved model's silhouette with the observation, [0, 1]
  /// (track.json silhouette_iou). The observation is pulled towards the
  /// model, so it stays high for a thin link far off: the gap below is the
  /// sharper evidence.
  double iou = 0.0;
  /// How far, on average along the model's contour, the model claims pixels
  /// that the observation does not confirm, px (unconfirmed_gap_px; track.json
  /// silhouette_gap_px). Compared with TrackerOptions' lost_gap_* limits.
  double gap_px = 0.0;
};

/// Time of a modality's observe(), ms (summed into track.json's split).
struct ObserveTiming {
  double segment_ms = 0.0;    ///< segmentation (or other per-pixel image processing)
  double correspond_ms = 0.0; ///< association of model and image
};

class Modality {
 public:
  virtual ~Modality() = default;
  /// The name it is registered and listed under ("silhouette").
  virtual std::string name() const = 0;
  /// What the render of every round must contain for this modality.
  virtual RenderNeeds render_needs() const = 0;
  /// Start of an outer round: forget the last round's observations of every camera.
  virtual void begin_round() = 0;
  /// Tracking thread, after camera view.camera's render: takes what it needs
  /// of it. False: nothing to observe in this camera this round (observe()
  /// is then not called for it).
  virtual bool prepare(const CameraView& view) = 0;
  /// The image side of one camera (segmentation, correspondences, ...). May
  /// run on a worker thread, concurrently with other cameras (never with
  /// the same camera). Touches only this camera's scratch.
  virtual void observe(const CameraView& view, ObserveTiming* timing) = 0;
  /// Tracking thread, after every camera's observe(): adds the camera's
  /// residuals of this round. Blocks must stay valid until the next begin_round().
  virtual void add_residuals(int camera, SolveInput& input) = 0;
  /// Residuals added for this camera in this round (track.json "correspondences").
  virtual int observations(int camera) const = 0;
  /// Image distance of this round's observations at the configuration in
  /// `data`, summed squares (px²) and count, for residual_px; none by default.
  virtual void image_residuals(const ChainData& /*data*/, double* /*sum_px2*/, int* /*count*/) const {}
  /// After the frame's last round: agreement of the model at the solved
  /// state with camera `camera`'s observation, or nothing when this
  /// modality gives no verdict. `converged`: the last solve moved the model
  /// by at most convergence_px, so the round's render may stand for the
  /// solved state. The tracker turns the worst agreement over modalities
  /// into the frame's confidence and lost flag (TrackerOptions lost_*).
  virtual std::optional<CameraAgreement> agreement(int camera, bool converged, const FinalRender& render_final) = 0;
  /// The tracker kept a frame that is not lost and learns its appearance
  /// (every few such frames, TrackerOptions' colour schedule): `tracked`,
  /// CV_8UC1 of `roi`, is the tracked links' visible silhouette at the
  /// frame's state in camera `camera`'s undistorted full-size `image`. A
  /// modality that learns the object's look learns here, never in
  /// agreement(), which also judges attempts the tracker discards (a
  /// retry, a search's candidate). Nothing by default.
  virtual void learn(int /*camera*/, const cv::Mat& /*image*/, const cv::Rect& /*roi*/, const cv::Mat& /*tracked*/) {}
};

/// What a modality factory is given.
struct ModalityContext {
  const Mechanism* mechanism = nullptr;
  const std::vector<PinholeCamera>* cameras = nullptr;
  const TrackerOptions* options = nullptr;
  /// On a coarse pyramid level: the same modality of the full-size level
  /// (built first, alive while this one is used; neither reads the other
  /// when destroyed), whose learned state (the region modality's colours) a
  /// coarse level may read. Null on the full-size level.
  const Modality* finest = nullptr;
};

using ModalityFactory = std::function<std::unique_ptr<Modality>(const ModalityContext&)>;

/// Registers a modality under `name` (replacing one of the same name). The
/// tracker builds TrackerOptions::modalities from this registry; the built-in
/// "silhouette" is always registered.
void register_modality(const std::string& name, ModalityFactory factory);
/// The registered names, sorted.
std::vector<std::string> registered_modalities();
/// Builds the named modality; throws InputError naming the known modalities
/// when `name` is not registered.
std::unique_ptr<Modality> make_modality(const std::string& name, const ModalityContext& context);

}  // namespace lct
