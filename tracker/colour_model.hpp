#pragma once
/// The object's and the background's colours in one camera, for scoring
/// re-detection hypotheses (tracker.hpp, recovery): two RGB histograms
/// (16 bins per channel) learned from frames the tracker was confident of
/// (inside the tracked silhouette / the rest of its region of interest),
/// blended over time, and the per-colour posterior
/// P(object | colour) = h_obj / (h_obj + h_bg) of the normalised histograms.
/// Before anything is learned (frame 0's search), `separation` scores a
/// hypothesis by its own split of the colours.
#include <vector>

#include <opencv2/core.hpp>

namespace lct {

class ColourModel {
 public:
  ColourModel();

  /// Blends the histograms of `roi` of `image_bgr` (CV_8UC3, full image)
  /// split by `inside` (CV_8UC1 of roi.size(), nonzero = the object) into
  /// the model: weight `rate` in (0, 1] for the new frame (1 on the first
  /// update). Does nothing when either side is empty.
  void update(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& inside, double rate);
  bool ready() const { return ready_; }

  /// Agreement of a hypothesis: mean P(object | colour) over the pixels of
  /// `inside` minus its mean over the other pixels of `roi`, in [−1, 1];
  /// −1 when either side is empty or the model is not ready.
  double score(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& inside) const;

  /// How well a silhouette alone splits the colours, with nothing learned:
  /// 1 − the Bhattacharyya coefficient of the RGB histograms (8 bins per
  /// channel) of the pixels of `inside` and of the other pixels of `roi`,
  /// in [0, 1]: 1 when no colour occurs on both sides, 0 when both sides
  /// have the same colours or either is empty. The silhouette that lies on
  /// the object has the object's colours inside and the background's
  /// around it; one that is partly off mixes them on both sides.
  static double separation(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& inside);

  /// P(object | colour) of one BGR pixel; 0.5 before anything is learned
  /// and for a colour seen on neither side.
  float posterior(const uchar* bgr) const { return posterior_[bin(bgr)]; }

 private:
  static int bin(const uchar* bgr);
  std::vector<float> object_, background_, posterior_;
  std::vector<float> scratch_object_, scratch_background_;
  bool ready_ = false;
};

}  // namespace lct
