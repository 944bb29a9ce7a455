#include "tracker/debug.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "tracker/image_ops.hpp"

namespace lct {
namespace {

bool to_pixel(const PinholeCamera& camera, const Vec3& p_world, cv::Point2d* px) {
  const Vec3 pc = camera.to_camera(p_world);
  if (!(pc.z() > 1e-6)) return false;
  const Eigen::Vector2d uv = camera.project_camera(pc);
  if (!uv.allFinite() || std::abs(uv.x()) > 1e6 || std::abs(uv.y()) > 1e6) return false;
  *px = cv::Point2d(uv.x(), uv.y());
  return true;
}

void draw_constraints(cv::Mat& img, const Mechanism& mechanism, const State& state, const PinholeCamera& camera,
                      double half_length_m) {
  ChainData data = make_chain_data(mechanism);
  forward_kinematics(mechanism, state, data);
  for (const Constraint& c : mechanism.constraints) {
    const Vec3 p_a = data.T_world_link[c.link_a] * c.p_a;
    cv::Point2d pa_px;
    if (c.type == ConstraintType::kPointOnLine) {
      const SE3& T = data.T_world_link[c.link_b];
      const Vec3 n_b = c.line_b.n.normalized();
      const Vec3 n = T.linear() * n_b;
      const Vec3 q = T * (n_b.cross(c.line_b.m));  // the line's point closest to link_b's origin
      const Vec3 centre = q + n * n.dot(p_a - q);  // the line's point closest to the constrained point
      cv::Point2d a, b;
      if (to_pixel(camera, centre - half_length_m * n, &a) && to_pixel(camera, centre + half_length_m * n, &b))
        cv::line(img, a, b, cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
    } else {
      cv::Point2d pb;
      if (to_pixel(camera, data.T_world_link[c.link_b] * c.p_b, &pb))
        cv::circle(img, pb, 4, cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
    }
    if (to_pixel(camera, p_a, &pa_px)) cv::circle(img, pa_px, 3, cv::Scalar(0, 128, 255), cv::FILLED, cv::LINE_AA);
  }
}

std::string numbered(const char* what, int camera, int frame) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s_c%d_%06d.png", what, camera, frame);
  return buf;
}

}  // namespace

cv::Mat draw_overlay(const cv::Mat& image_bgr, const std::vector<cv::Point>& segmented_contour,
                     const std::vector<cv::Point>& model_contour_px,
                     const std::vector<ContourCorrespondence>& correspondences) {
  cv::Mat out;
  if (image_bgr.type() == CV_8UC3) out = image_bgr.clone();
  else if (image_bgr.type() == CV_8UC1) cv::cvtColor(image_bgr, out, cv::COLOR_GRAY2BGR);
  else throw std::logic_error("draw_overlay: image must be CV_8UC3 or CV_8UC1");
  const cv::Rect frame(0, 0, out.cols, out.rows);
  for (const ContourCorrespondence& c : correspondences) {
    cv::line(out, cv::Point(cvRound(c.model_px.x()), cvRound(c.model_px.y())),
             cv::Point(cvRound(c.image_px.x()), cvRound(c.image_px.y())), cv::Scalar(0, 255, 255), 1,
             cv::LINE_AA);
  }
  for (const cv::Point& p : model_contour_px)
    if (frame.contains(p)) out.at<cv::Vec3b>(p) = cv::Vec3b(0, 255, 0);
  for (const cv::Point& p : segmented_contour)
    if (frame.contains(p)) out.at<cv::Vec3b>(p) = cv::Vec3b(255, 0, 255);
  return out;
}

cv::Mat debug_overlay(const cv::Mat& image_bgr, const CameraStage& stage, bool segmented,
                      const std::vector<ContourCorrespondence>& correspondences, const Mechanism& mechanism,
                      const State& state, const PinholeCamera& camera, double line_half_length_m) {
  std::vector<ContourCorrespondence> pairs;
  pairs.reserve(correspondences.size());
  for (const ContourCorrespondence& v : correspondences) {
    ContourCorrespondence c;
    c.link = v.link;
    c.model_px = v.model_px;
    c.image_px = v.image_px;
    pairs.push_back(c);
  }
  const std::vector<cv::Point> none;
  const std::vector<cv::Point> model = segmented ? stage.model_contour_px() : none;
  cv::Mat out = draw_overlay(image_bgr, segmented ? stage.segmented_contour() : none, model, pairs);
  draw_constraints(out, mechanism, state, camera, line_half_length_m);
  if (segmented) cv::rectangle(out, stage.roi(), cv::Scalar(128, 128, 128), 1);
  return out;
}

void write_debug_images(const std::filesystem::path& dir, int frame, int camera, const cv::Mat& image_bgr,
                        const CameraStage& stage, bool segmented,
                        const std::vector<ContourCorrespondence>& correspondences, const Mechanism& mechanism,
                        const State& state, const PinholeCamera& camera_model) {
  const cv::Mat overlay =
      debug_overlay(image_bgr, stage, segmented, correspondences, mechanism, state, camera_model);
  const std::filesystem::path overlay_file = dir / numbered("overlay", camera, frame);
  if (!cv::imwrite(overlay_file.string(), overlay))
    throw std::runtime_error(overlay_file.string() + ": cannot write the debug overlay");
  cv::Mat heat(image_bgr.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  if (segmented && !stage.phi().empty()) phi_heatmap(stage.phi()).copyTo(heat(stage.roi()));
  const std::filesystem::path phi_file = dir / numbered("phi", camera, frame);
  if (!cv::imwrite(phi_file.string(), heat)) throw std::runtime_error(phi_file.string() + ": cannot write the Φ heat map");
}

cv::Mat depth_overlay(const cv::Mat& depth_m, const std::vector<DepthPair>& pairs, const Mechanism& mechanism,
                      const State& state, const PinholeCamera& camera, double scale_mm) {
  if (depth_m.type() != CV_32FC1) throw std::logic_error("depth_overlay: depth must be CV_32FC1");
  cv::Mat valid = depth_m > 0.0f;
  double z0 = 0.0, z1 = 1.0;
  if (cv::countNonZero(valid) > 0) cv::minMaxLoc(depth_m, &z0, &z1, nullptr, nullptr, valid);
  if (!(z1 > z0)) z1 = z0 + 1e-3;
  cv::Mat grey;
  depth_m.convertTo(grey, CV_8U, -200.0 / (z1 - z0), 230.0 + 200.0 * z0 / (z1 - z0));
  grey.setTo(0, ~valid);
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  ChainData data = make_chain_data(mechanism);
  forward_kinematics(mechanism, state, data);
  const cv::Rect frame(0, 0, out.cols, out.rows);
  for (const DepthPair& d : pairs) {
    const SE3& T = data.T_world_link[d.link];
    const double r_mm = 1e3 * (T.linear() * d.n_link).dot(T * d.p_link - d.q_world);
    const Eigen::Vector2d uv = camera.project(d.q_world);
    const cv::Point px(cvRound(uv.x()), cvRound(uv.y()));
    if (!frame.contains(px)) continue;
    // The normal faces the camera: r > 0 is the model behind the measured surface.
    const double t = std::clamp(r_mm / scale_mm, -1.0, 1.0);
    const cv::Scalar colour = t >= 0.0 ? cv::Scalar(0, 255 * (1.0 - t), 255 * t) : cv::Scalar(-255 * t, 255 * (1.0 + t), 0);
    cv::circle(out, px, 1, colour, cv::FILLED);
  }
  return out;
}

void write_depth_debug_image(const std::filesystem::path& dir, int frame, int camera, const cv::Mat& depth_m,
                             const std::vector<DepthPair>& pairs, const Mechanism& mechanism, const State& state,
                             const PinholeCamera& camera_model) {
  const std::filesystem::path file = dir / numbered("depth", camera, frame);
  if (!cv::imwrite(file.string(), depth_overlay(depth_m, pairs, mechanism, state, camera_model)))
    throw std::runtime_error(file.string() + ": cannot write the depth overlay");
}

cv::Mat region_overlay(const cv::Mat& image_bgr, const std::vector<RegionModality::Line>& lines, double agree_px,
                       const Mechanism& mechanism, const State& state, const PinholeCamera& camera,
                       double line_half_length_m) {
  cv::Mat out = draw_overlay(image_bgr, {}, {}, {});
  for (const RegionModality::Line& l : lines) {
    const cv::Point2d a(l.model_px.x(), l.model_px.y()), b(l.image_px.x(), l.image_px.y());
    const cv::Scalar colour = std::abs(l.offset_px) <= agree_px ? cv::Scalar(0, 255, 0)
                              : l.offset_px < 0.0               ? cv::Scalar(0, 0, 255)
                                                                : cv::Scalar(255, 128, 0);
    cv::line(out, a, b, colour, 1, cv::LINE_AA);
    cv::circle(out, a, 1, colour, cv::FILLED);
  }
  draw_constraints(out, mechanism, state, camera, line_half_length_m);
  return out;
}

void write_region_debug_image(const std::filesystem::path& dir, int frame, int camera, const cv::Mat& image_bgr,
                              const std::vector<RegionModality::Line>& lines, double agree_px,
                              const Mechanism& mechanism, const State& state, const PinholeCamera& camera_model) {
  const std::filesystem::path file = dir / numbered("region", camera, frame);
  if (!cv::imwrite(file.string(), region_overlay(image_bgr, lines, agree_px, mechanism, state, camera_model)))
    throw std::runtime_error(file.string() + ": cannot write the region overlay");
}

}  // namespace lct
