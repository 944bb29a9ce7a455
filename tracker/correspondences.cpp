#include "tracker/correspondences.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "tracker/image_ops.hpp"

namespace lct {

double robust_weight(double distance_px, const CorrespondenceOptions& options) {
  return robust_weight(options.robust, distance_px * distance_px, options.robust_scale_px);
}

CorrespondenceFinder::CorrespondenceFinder(const CorrespondenceOptions& options) : options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("CorrespondenceFinder: " + why);
}

void CorrespondenceFinder::find(const ModelProjection& model, const cv::Mat& segmented_mask,
                                const PinholeCamera& camera, std::vector<ContourCorrespondence>* out) {
  if (out == nullptr) throw std::logic_error("CorrespondenceFinder::find: out must not be null");
  const cv::Size size = model.roi.size();
  std::ostringstream err;
  if (model.roi.empty()) err << "model.roi is empty";
  else if (model.link_id.type() != CV_16UC1 || model.link_id.size() != size)
    err << "model.link_id must be CV_16UC1 of the roi size " << size << ", got type " << model.link_id.type()
        << " size " << model.link_id.size();
  else if (model.points.type() != CV_32FC3 || model.points.size() != size)
    err << "model.points must be CV_32FC3 of the roi size " << size << ", got type " << model.points.type()
        << " size " << model.points.size();
  else if (!model.occluded.empty() && (model.occluded.type() != CV_8UC1 || model.occluded.size() != size))
    err << "model.occluded must be empty or CV_8UC1 of the roi size " << size;
  else if (segmented_mask.type() != CV_8UC1 || segmented_mask.size() != size)
    err << "segmented_mask must be CV_8UC1 of the roi size " << size << ", got type " << segmented_mask.type()
        << " size " << segmented_mask.size();
  if (!err.str().empty()) throw std::logic_error("CorrespondenceFinder::find: " + err.str());

  out->clear();
  const cv::Point origin(0, 0);
  mask_contour(segmented_mask, model.occluded, origin, &seg_contour_);
  if (seg_contour_.empty()) return;
  model_contour(model.link_id, model.occluded, origin, &model_contour_);
  if (model_contour_.empty()) return;

  // Labelled distance transform from the segmented contour; the label of a
  // target pixel is its own, which gives the label → pixel table.
  targets_.create(size, CV_8UC1);
  targets_.setTo(255);
  for (const cv::Point& p : seg_contour_) targets_.at<uchar>(p) = 0;
  cv::distanceTransform(targets_, distance_, labels_, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  target_px_.assign(seg_contour_.size() + 1, cv::Point(-1, -1));
  for (const cv::Point& p : seg_contour_) {
    const int label = labels_.at<int>(p);
    if (label >= static_cast<int>(target_px_.size())) target_px_.resize(label + 1, cv::Point(-1, -1));
    target_px_[label] = p;
  }

  const int stride = options_.sample_stride_px;
  cell_used_.create((size.height + stride - 1) / stride, (size.width + stride - 1) / stride, CV_8UC1);
  cell_used_.setTo(0);
  const double max_d2 = options_.max_distance_px * options_.max_distance_px;
  for (const cv::Point& p : model_contour_) {
    uchar& used = cell_used_.at<uchar>(p.y / stride, p.x / stride);
    if (used) continue;
    used = 1;
    const int label = labels_.at<int>(p);
    if (label <= 0 || label >= static_cast<int>(target_px_.size())) continue;
    const cv::Point q = target_px_[label];
    if (q.x < 0) continue;
    const double dx = q.x - p.x, dy = q.y - p.y;
    const double d2 = dx * dx + dy * dy;
    if (d2 > max_d2) continue;
    const cv::Vec3f& pt = model.points.at<cv::Vec3f>(p);
    if (!std::isfinite(pt[0]) || !std::isfinite(pt[1]) || !std::isfinite(pt[2])) continue;
    ContourCorrespondence c;
    c.link = static_cast<int>(model.link_id.at<uint16_t>(p)) - 1;
    c.p_link = Vec3(pt[0], pt[1], pt[2]);
    c.model_px = Eigen::Vector2d(p.x + model.roi.x, p.y + model.roi.y);
    c.image_px = Eigen::Vector2d(q.x + model.roi.x, q.y + model.roi.y);
    c.ray_world = camera.ray_world(c.image_px);
    c.weight = robust_weight(options_.robust, d2, options_.robust_scale_px);
    if (c.weight <= 0.0) continue;
    out->push_back(c);
  }
}

Correspondence to_solver(const ContourCorrespondence& c) {
  Correspondence out;
  out.link = c.link;
  out.p_link = c.p_link;
  out.ray_world = c.ray_world;
  out.weight = c.weight;
  return out;
}

void append_to_solver(const std::vector<ContourCorrespondence>& contour, std::vector<Correspondence>* out) {
  if (out == nullptr) throw std::logic_error("append_to_solver: out must not be null");
  out->reserve(out->size() + contour.size());
  for (const ContourCorrespondence& c : contour) out->push_back(to_solver(c));
}

std::vector<ContourCorrespondence> find_correspondences(const ModelProjection& model,
                                                        const cv::Mat& segmented_mask,
                                                        const PinholeCamera& camera,
                                                        const CorrespondenceOptions& options) {
  CorrespondenceFinder finder(options);
  std::vector<ContourCorrespondence> out;
  finder.find(model, segmented_mask, camera, &out);
  return out;
}

}  // namespace lct
