#include "tracker/tracker_camera.hpp"

#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "tracker/correspondences.hpp"
#include "tracker/image_ops.hpp"

namespace lct {

void split_link_ids(const cv::Mat& ids, const cv::Mat& tracked_ids, const std::vector<LinkRole>& roles,
                    cv::Mat& link_id, cv::Mat& occluded, cv::Mat& fg) {
  link_id.create(ids.size(), CV_16UC1);
  if (tracked_ids.empty()) {
    occluded.release();
  } else {
    occluded.create(ids.size(), CV_8UC1);
  }
  fg.create(ids.size(), CV_8UC1);
  for (int y = 0; y < ids.rows; ++y) {
    const uint16_t* in = ids.ptr<uint16_t>(y);
    const uint16_t* behind = tracked_ids.empty() ? nullptr : tracked_ids.ptr<uint16_t>(y);
    uint16_t* out = link_id.ptr<uint16_t>(y);
    uchar* occ = behind ? occluded.ptr<uchar>(y) : nullptr;
    uchar* f = fg.ptr<uchar>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const int k = static_cast<int>(in[x]) - 1;
      const LinkRole role = (k >= 0 && k < static_cast<int>(roles.size())) ? roles[k] : LinkRole::kHidden;
      const bool tracked = k >= 0 && role == LinkRole::kTracked;
      out[x] = tracked ? in[x] : 0;
      f[x] = tracked ? 255 : 0;
      if (occ) occ[x] = (k >= 0 && !tracked && behind[x] != 0) ? 255 : 0;
    }
  }
}

struct CameraStage::Impl {
  Impl(const SegmentationOptions& seg, const CorrespondenceOptions& corr, std::vector<LinkRole> r)
      : roles(std::move(r)), segmenter(seg), finder(corr) {}

  std::vector<LinkRole> roles;
  Segmenter segmenter;
  CorrespondenceFinder finder;
  ModelProjection projection;
  cv::Mat silhouette;  ///< CV_8UC1 tracked-link mask of the projection
  cv::Mat phi0;
  SignedDistanceStorage phi0_storage;  ///< phi0's memory
  SegmentationResult seg;
  bool segmented = false;
  cv::Mat iou_ids, iou_occluded, iou_fg;  // scratch of iou_with
};

CameraStage::CameraStage(const SegmentationOptions& segmentation, const CorrespondenceOptions& correspondences,
                         std::vector<LinkRole> roles) {
  std::string why;
  if (!segmentation.is_valid(&why) || !correspondences.is_valid(&why))
    throw std::logic_error("CameraStage: unvalidated options: " + why);
  impl_ = std::make_unique<Impl>(segmentation, correspondences, std::move(roles));
}
CameraStage::~CameraStage() = default;
CameraStage::CameraStage(CameraStage&&) noexcept = default;
CameraStage& CameraStage::operator=(CameraStage&&) noexcept = default;

bool CameraStage::set_projection(const render::RenderOutput& full, const render::RenderOutput& tracked) {
  Impl& s = *impl_;
  if (!tracked.ids.empty() && tracked.roi != full.roi)
    throw std::logic_error("CameraStage::set_projection: the two renders cover different ROIs");
  s.projection.roi = full.roi;
  split_link_ids(full.ids, tracked.ids, s.roles, s.projection.link_id, s.projection.occluded, s.silhouette);
  s.projection.points = full.points;
  s.segmented = false;
  return cv::countNonZero(s.silhouette) > 0;
}

void CameraStage::segment(const cv::Mat& image_bgr, int iterations, bool near) {
  Impl& s = *impl_;
  signed_distance(s.silhouette, &s.phi0, &s.phi0_storage);
  // Unfinished: the tracker reads the mask; phi() finishes Φ for the debug output.
  s.segmenter.segment(image_bgr, s.phi0, s.projection.roi, &s.seg, s.projection.occluded, iterations, near,
                      /*finish=*/false);
  s.segmented = true;
}

void CameraStage::correspond(const PinholeCamera& camera, std::vector<ContourCorrespondence>* out) {
  Impl& s = *impl_;
  out->clear();
  if (!s.segmented) return;
  s.finder.find(s.projection, s.seg.mask, camera, out);
}

double CameraStage::iou_with(const render::RenderOutput& render) {
  Impl& s = *impl_;
  split_link_ids(render.ids, cv::Mat(), s.roles, s.iou_ids, s.iou_occluded, s.iou_fg);
  if (!s.segmented) return 0.0;
  if (render.roi != s.seg.roi) throw std::logic_error("CameraStage::iou_with: the render's ROI differs from the segmentation's");
  return silhouette_iou(s.iou_fg, s.seg.mask);
}

double CameraStage::projection_iou() const {
  const Impl& s = *impl_;
  if (!s.segmented) return 0.0;
  return silhouette_iou(s.silhouette, s.seg.mask);
}

double CameraStage::unconfirmed_gap(bool projection) const {
  const Impl& s = *impl_;
  if (!s.segmented) return 0.0;
  return unconfirmed_gap_px(projection ? s.silhouette : s.iou_fg, s.seg.mask);
}

const cv::Rect& CameraStage::roi() const { return impl_->projection.roi; }
bool CameraStage::has_segmentation() const { return impl_->segmented; }
const cv::Mat& CameraStage::phi() const {
  // Logically const: finishing Φ changes its values beyond the last
  // descent step's re-initialisation, never its sign (the mask).
  impl_->segmenter.finish_distance(&impl_->seg);
  return impl_->seg.phi;
}
const std::vector<cv::Point>& CameraStage::segmented_contour() const { return impl_->seg.contour; }

std::vector<cv::Point> CameraStage::model_contour_px() const {
  std::vector<cv::Point> out;
  if (impl_->projection.link_id.empty()) return out;
  model_contour(impl_->projection.link_id, impl_->projection.occluded, impl_->projection.roi.tl(), &out);
  return out;
}

}  // namespace lct
