#pragma once
/// Image helpers shared by the segmentation, the correspondences and the
/// tracker's debug output: silhouette contours, IoU, Φ heat maps.
/// Contour pixels are returned in full-image coordinates (`offset` added).
#include <opencv2/core.hpp>

#include <vector>

namespace lct {

/// Inside pixels (mask != 0, CV_8UC1) with a 4-neighbour outside, appended to
/// *out after clearing it, shifted by `offset` (the ROI's top-left corner).
/// Pixels on the border of `mask` are not contour pixels (what lies beyond is
/// unknown), nor are pixels with a 4-neighbour marked in `exclude` (empty, or
/// CV_8UC1 of mask's size: e.g. where a static occluder hides the object, the
/// edge is an occlusion edge, not the object's silhouette).
void mask_contour(const cv::Mat& mask, const cv::Mat& exclude, const cv::Point& offset,
                  std::vector<cv::Point>* out);

/// Projected model contour (sect. 2.4): pixels of a tracked link (link_id != 0,
/// CV_16UC1) with a 4-neighbour of background (0), excluding the mask border
/// and pixels with a 4-neighbour marked in `occluded` (empty or CV_8UC1: pixels
/// where a static occluder hides a tracked link). Link-to-link boundaries are
/// not contour. Full-image coordinates (`offset` added).
void model_contour(const cv::Mat& link_id, const cv::Mat& occluded, const cv::Point& offset,
                   std::vector<cv::Point>* out);

/// Foreground of a link-id image (CV_16UC1): 255 where link_id != 0, CV_8UC1.
cv::Mat foreground_mask(const cv::Mat& link_id);

/// Intersection over union of two CV_8UC1 masks of equal size (nonzero =
/// inside). 0 when both are empty, so an object out of view counts as lost.
double silhouette_iou(const cv::Mat& a_mask, const cv::Mat& b_mask);

/// Mean one-sided gap between a model silhouette and what the image
/// shows, px: the number of pixels inside `model_mask` but outside
/// `observed_mask` divided by the model's contour length (inside pixels of
/// model_mask with a 4-neighbour outside it; the mask border counts as
/// outside). A model shifted by d px against an observed square of side s
/// gives d s / (4 s − 4) ≈ d / 4. Both CV_8UC1 of one size (nonzero =
/// inside); 0 when the model is empty. Unlike the IoU it grows only where
/// the model claims pixels that the observation does not confirm.
double unconfirmed_gap_px(const cv::Mat& model_mask, const cv::Mat& observed_mask);

/// Mean width of a silhouette, px: 2 · its pixels / its contour pixels
/// (inside pixels with a 4-neighbour outside; the mask border counts as
/// outside), CV_8UC1, nonzero = inside. A bar w px wide and L long along
/// an axis gives 2 w L / (2 L + 2 w − 4) ≈ w; at 45° about √2 w (an edge's
/// contour pixels are 1/√2 per unit length there); a disc of radius r
/// about 1.11 r (its contour pixels number about 4 √2 r). Any inside pixel
/// reads at least 2 (a 1 px line: 2). 0 when empty.
double mask_mean_width_px(const cv::Mat& mask);

/// A continuous rows × cols Mat of `type` over `storage`, which is
/// reallocated only when it must grow: a ROI that changes its size by a
/// pixel every frame then neither allocates nor faults fresh pages in.
/// OpenCV functions given the result as their output write into it (their
/// create() finds the size and type already right). The result shares
/// storage's memory: one storage per live buffer.
cv::Mat fit_buffer(cv::Mat& storage, int rows, int cols, int type);

/// Colour map of Φ (CV_32FC1, px): blue outside (Φ ≤ 0) through white at the
/// zero level to red inside, saturated at ±range_px; pixels where Φ changes
/// sign towards the right or lower neighbour are black. CV_8UC3.
cv::Mat phi_heatmap(const cv::Mat& phi, double range_px = 10.0);

}  // namespace lct
