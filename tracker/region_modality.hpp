#pragma once
/// The region modality: the image side of the fast profile, and beside the
/// level set in the paper profile's default on RGB-D sequences. No level set:
/// per camera, the model's contour is sampled (RegionOptions::stride_px)
/// and along a short line through each sample, normal to the contour
/// (±line_px), the colour histograms' posterior P(object | colour)
/// (tracker/colour_model.hpp) gives the most likely step from object to
/// background: the split of the line that maximises
///   Σ_{inside} log P(object | c) + Σ_{outside} log P(background | c).
/// Each step, refined to a sub-pixel offset along the normal, is paired
/// with its model contour point as a point-on-ray row of eq. 7, in the same
/// solve as the constraint rows. These are the correspondence lines of RBOT
/// and M3T with the discrete step instead of their smoothed one.
///
/// The histograms are learned from frame 0's start state, replaced by
/// those of the first frame the tracker keeps and does not flag lost, and
/// blended with later such frames on its colour schedule (Modality::learn;
/// RegionOptions::learning_rate), never from an attempt it may discard. A coarse pyramid level reads the
/// full-size level's (ModalityContext::finest): learning from a coarse
/// retry's own start state, the state it doubts, left the piston-fast
/// gate's frame 1 15.5° off. (When frame 0 has no start and is searched,
/// its first candidate's state is what is learned first.) Its verdict for the lost flag: the
/// fraction of the solved model's lines whose step lies within agree_px of
/// the model's contour (CameraAgreement::iou) and the mean distance by which
/// the steps lie inside the model beyond agree_px (gap_px, over the lines
/// that show a step; a line without one does not agree, one that leaves
/// the image is not counted).
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "tracker/colour_model.hpp"
#include "tracker/modality.hpp"

namespace lct {

class RegionModality final : public Modality {
 public:
  /// Registered as "region" (tracker/modality.cpp).
  explicit RegionModality(const ModalityContext& context);

  std::string name() const override { return "region"; }
  RenderNeeds render_needs() const override;
  void begin_round() override;
  bool prepare(const CameraView& view) override;
  void observe(const CameraView& view, ObserveTiming* timing) override;
  void add_residuals(int camera, SolveInput& input) override;
  int observations(int camera) const override { return static_cast<int>(cams_[camera].lines.size()); }
  void image_residuals(const ChainData& data, double* sum_px2, int* count) const override;
  std::optional<CameraAgreement> agreement(int camera, bool converged, const FinalRender& render_final) override;
  void learn(int camera, const cv::Mat& image, const cv::Rect& roi, const cv::Mat& tracked) override;

  /// One correspondence line's outcome.
  struct Line {
    int link = 0;                 ///< link index
    Vec3 p_link;                  ///< the model contour point, link frame (m)
    Eigen::Vector2d model_px;     ///< the model contour pixel, full image of the level
    Eigen::Vector2d image_px;     ///< the step's last object pixel along the normal
    double offset_px = 0.0;       ///< image_px − model_px along the outward normal, px
    PluckerLine ray_world;        ///< the ray through image_px
    double weight = 0.0;
  };
  /// This round's lines of camera `camera` (tests, debug).
  const std::vector<Line>& lines(int camera) const { return cams_[camera].lines; }

  /// Where the step from object to background lies along one line, px from
  /// the start point along `normal` (outward, unit): `start` is the model's
  /// last object pixel, so 0 is a step where the model has it. Nothing when
  /// the line leaves the image or shows no step (the best split is at an
  /// end). `scratch` is reused between calls.
  static std::optional<double> find_step(const cv::Mat& image_bgr, const ColourModel& colours,
                                         const cv::Point2d& start, const cv::Point2d& normal, int line_px,
                                         std::vector<double>* scratch);
  /// Whether every sample of that line lies in an image of `size`.
  static bool line_in_image(const cv::Size& size, const cv::Point2d& start, const cv::Point2d& normal, int line_px);

 private:
  struct Sample {
    cv::Point px;         ///< ROI pixel
    cv::Point2d normal;   ///< outward unit normal
  };
  struct Camera {
    ColourModel colours;
    cv::Rect roi;
    cv::Mat link_id, occluded, fg, depth;  ///< tracked ids, occluders in front at the contour, tracked silhouette, camera Z
    std::vector<SE3> T_link_world;         ///< the render's link poses, inverted once per round
    cv::Mat final_link_id, final_occluded, final_fg;
    std::vector<cv::Point> contour;
    cv::Mat cell_used;
    std::vector<Sample> samples;
    /// observe()'s search of each of `samples`, for agreement() at the same
    /// state: `looked` false where observe() did not search (no depth there).
    struct Step {
      bool looked = false;
      std::optional<double> offset_px;  ///< the step found, px along the normal
    };
    std::vector<Step> steps;
    bool samples_observed = false;  ///< `samples` and `steps` are this round's observe()'s
    std::vector<Line> lines;
    std::vector<double> scratch;
    const cv::Mat* image = nullptr;  ///< the last prepared image (the frame's, until its end)
    bool provisional = false;        ///< the colours are the start state's, not yet a kept frame's
    bool prepared = false;
  };

  /// cam.occluded: the pixels of other links in front of the model's
  /// silhouette beside it (ROI of the render's `ids` and `depth`).
  void mark_occlusion_edges(Camera& cam, const cv::Mat& ids, const cv::Mat& depth) const;
  /// Samples of `fg`'s contour (link ids `link_id`, occluder `occluded`),
  /// each with its outward normal; a pixel whose background neighbours lie
  /// on opposite sides (a part a pixel or two wide) gives none.
  void sample_contour(Camera& cam, const cv::Mat& link_id, const cv::Mat& occluded, const cv::Mat& fg) const;

  /// Camera c's histograms: this level's, or the full-size level's.
  const ColourModel& colours(int c) const { return finest_ ? finest_->cams_[c].colours : cams_[c].colours; }

  const std::vector<PinholeCamera>* cameras_;
  const RegionModality* finest_ = nullptr;  ///< the full-size level's (on a coarse level)
  RegionOptions options_;
  std::vector<LinkRole> roles_;
  std::vector<Camera> cams_;
};

}  // namespace lct
