// Contour correspondences (sect. 2.4): rays, thresholds, model points, occlusion.
#include "tracker/correspondences.hpp"

#include <catch2/catch.hpp>

#include "tests/throws_bug.hpp"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <utility>

#include "core/error.hpp"
#include "tests/scenes/synthetic_scene.hpp"
#include "tracker/debug.hpp"
#include "tracker/image_ops.hpp"
#include "tracker/segmentation.hpp"

namespace {

lct::PinholeCamera make_camera() {
  lct::PinholeCamera cam;
  cam.K << 520.0, 0.0, 319.5, 0.0, 515.0, 241.0, 0.0, 0.0, 1.0;
  cam.width = 640;
  cam.height = 480;
  cam.T_cam_world = Eigen::AngleAxisd(0.3, lct::Vec3(0.2, 1.0, -0.4).normalized());
  cam.T_cam_world.translation() = lct::Vec3(0.05, -0.1, 0.8);
  return cam;
}

/// Two links side by side (ids 1 and 2, touching) in a 200×160 ROI at (150, 120);
/// points encode their own ROI pixel: (x, y, link) / 1000.
lct::ModelProjection make_model() {
  lct::ModelProjection m;
  m.roi = cv::Rect(150, 120, 200, 160);
  m.link_id = cv::Mat::zeros(m.roi.size(), CV_16UC1);
  m.link_id(cv::Rect(40, 40, 60, 70)).setTo(1);
  m.link_id(cv::Rect(100, 50, 50, 50)).setTo(2);
  m.points.create(m.roi.size(), CV_32FC3);
  for (int y = 0; y < m.roi.height; ++y)
    for (int x = 0; x < m.roi.width; ++x)
      m.points.at<cv::Vec3f>(y, x) = cv::Vec3f(x * 1e-3f, y * 1e-3f, m.link_id.at<uint16_t>(y, x) * 1e-3f);
  return m;
}

cv::Mat shifted_mask(const cv::Mat& link_id, int dx, int dy) {
  cv::Mat fg = lct::foreground_mask(link_id), out;
  const cv::Mat t = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(fg, out, t, fg.size(), cv::INTER_NEAREST);
  return out;
}

double nearest_distance(const std::vector<cv::Point>& pts, const Eigen::Vector2d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const cv::Point& p : pts) best = std::min(best, std::hypot(p.x - q.x(), p.y - q.y()));
  return best;
}

}  // namespace

TEST_CASE("correspondence rays pass within 0.01 px of their pixel centres", "[tracker][correspondences]") {
  const lct::PinholeCamera cam = make_camera();
  const lct::ModelProjection model = make_model();
  const cv::Mat seg = shifted_mask(model.link_id, 3, 2);
  const auto corr = lct::find_correspondences(model, seg, cam);
  REQUIRE(corr.size() > 50);
  for (const auto& c : corr) {
    REQUIRE(c.ray_world.n.norm() == Approx(1.0).margin(1e-12));
    // Moment m = c × n with c the camera centre.
    REQUIRE((c.ray_world.m - cam.center_world().cross(c.ray_world.n)).norm() < 1e-12);
    for (const double depth : {0.3, 1.7, 25.0}) {
      const lct::Vec3 x = cam.center_world() + depth * c.ray_world.n;
      REQUIRE((cam.project(x) - c.image_px).norm() < 0.01);
    }
  }
}

TEST_CASE("correspondences pair model contour with the nearest segmented contour pixel",
          "[tracker][correspondences]") {
  const lct::PinholeCamera cam = make_camera();
  const lct::ModelProjection model = make_model();
  const cv::Mat seg = shifted_mask(model.link_id, 3, 2);
  std::vector<cv::Point> seg_contour, model_contour;
  lct::mask_contour(seg, cv::Mat(), model.roi.tl(), &seg_contour);
  lct::model_contour(model.link_id, cv::Mat(), model.roi.tl(), &model_contour);
  const std::set<std::pair<int, int>> seg_set = [&] {
    std::set<std::pair<int, int>> s;
    for (const auto& p : seg_contour) s.emplace(p.x, p.y);
    return s;
  }();
  const std::set<std::pair<int, int>> model_set = [&] {
    std::set<std::pair<int, int>> s;
    for (const auto& p : model_contour) s.emplace(p.x, p.y);
    return s;
  }();

  lct::CorrespondenceOptions opt;
  opt.sample_stride_px = 1;
  opt.robust = lct::RobustLoss::kNone;
  const auto corr = lct::find_correspondences(model, seg, cam, opt);
  // The link-to-link boundary is not contour: every model contour pixel is a correspondence.
  CHECK(corr.size() == model_contour.size());
  for (const auto& c : corr) {
    const cv::Point m(static_cast<int>(c.model_px.x()), static_cast<int>(c.model_px.y()));
    REQUIRE(model_set.count({m.x, m.y}) == 1);
    REQUIRE(seg_set.count({static_cast<int>(c.image_px.x()), static_cast<int>(c.image_px.y())}) == 1);
    const cv::Point local = m - model.roi.tl();
    REQUIRE(c.link == model.link_id.at<uint16_t>(local) - 1);
    const cv::Vec3f pt = model.points.at<cv::Vec3f>(local);
    REQUIRE(c.p_link.x() == Approx(pt[0]));
    REQUIRE(c.p_link.y() == Approx(pt[1]));
    REQUIRE(c.p_link.z() == Approx(pt[2]));
    REQUIRE(c.p_link.z() == Approx((c.link + 1) * 1e-3));
    const double d = (c.model_px - c.image_px).norm();
    REQUIRE(d <= opt.max_distance_px);
    REQUIRE(d <= 1.03 * nearest_distance(seg_contour, c.model_px) + 1e-9);
    REQUIRE(c.weight == 1.0);
  }
}

TEST_CASE("pairs beyond the distance threshold are dropped, robust weights fall with distance",
          "[tracker][correspondences]") {
  const lct::PinholeCamera cam = make_camera();
  const lct::ModelProjection model = make_model();
  const cv::Mat seg = shifted_mask(model.link_id, 6, 0);
  lct::CorrespondenceOptions opt;
  opt.sample_stride_px = 1;
  const auto all = lct::find_correspondences(model, seg, cam, opt);
  opt.max_distance_px = 4.0;
  const auto near = lct::find_correspondences(model, seg, cam, opt);
  REQUIRE(all.size() > near.size());
  REQUIRE_FALSE(near.empty());
  // Horizontal edges are matched at 0 px, the left and right flanks at 6 px.
  int far_pairs = 0;
  for (const auto& c : all) {
    const double d = (c.model_px - c.image_px).norm();
    if (d > 4.0) ++far_pairs;
    CHECK(c.weight == Approx(lct::robust_weight(d, opt)));
    if (d > opt.robust_scale_px) CHECK(c.weight < 1.0);
  }
  CHECK(all.size() - near.size() == static_cast<size_t>(far_pairs));
  for (const auto& c : near) CHECK((c.model_px - c.image_px).norm() <= 4.0);

  opt.robust = lct::RobustLoss::kTukey;
  CHECK(lct::robust_weight(0.0, opt) == 1.0);
  CHECK(lct::robust_weight(opt.robust_scale_px, opt) == 0.0);
  opt.robust = lct::RobustLoss::kHuber;
  CHECK(lct::robust_weight(2.0 * opt.robust_scale_px, opt) == Approx(0.5));
}

TEST_CASE("identical segmented and model silhouettes give zero distances", "[tracker][correspondences]") {
  const lct::PinholeCamera cam = make_camera();
  const lct::ModelProjection model = make_model();
  const cv::Mat seg = lct::foreground_mask(model.link_id);
  CHECK(lct::silhouette_iou(seg, seg) == 1.0);
  const auto corr = lct::find_correspondences(model, seg, cam);
  REQUIRE(corr.size() > 50);
  for (const auto& c : corr) {
    CHECK((c.model_px - c.image_px).norm() == 0.0);
    CHECK(c.weight == 1.0);
  }
  // Stride 2: at most one sample per 2×2 cell, still covering the contour.
  std::vector<cv::Point> contour;
  lct::model_contour(model.link_id, cv::Mat(), model.roi.tl(), &contour);
  CHECK(corr.size() < contour.size());
  CHECK(corr.size() > contour.size() / 3);
}

TEST_CASE("model contour next to a static occluder is not a silhouette edge", "[tracker][correspondences]") {
  const lct::PinholeCamera cam = make_camera();
  lct::ModelProjection model = make_model();
  // The occluder hides link 1 below row 90: link pixels stop there.
  model.occluded = cv::Mat::zeros(model.roi.size(), CV_8UC1);
  model.occluded(cv::Rect(30, 90, 80, 40)).setTo(255);
  model.link_id(cv::Rect(30, 90, 80, 40)).setTo(0);
  const cv::Mat seg = lct::foreground_mask(model.link_id);
  lct::CorrespondenceOptions opt;
  opt.sample_stride_px = 1;
  const auto corr = lct::find_correspondences(model, seg, cam, opt);
  REQUIRE_FALSE(corr.empty());
  auto next_to_occluder = [&](const Eigen::Vector2d& px) {
    const cv::Point p(static_cast<int>(px.x()) - model.roi.x, static_cast<int>(px.y()) - model.roi.y);
    for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)})
      if (model.occluded.at<uchar>(p + d) != 0) return true;
    return false;
  };
  for (const auto& c : corr) {
    CHECK_FALSE(next_to_occluder(c.model_px));
    CHECK_FALSE(next_to_occluder(c.image_px));
    if (c.link == 0) CHECK(c.model_px.y() - model.roi.y < 89);  // row 89 of link 1 borders the occluder
  }
  // Without the occluder mask the occlusion edge (row 89, x 40..99) is contour.
  model.occluded.release();
  const auto with_edge = lct::find_correspondences(model, seg, cam, opt);
  CHECK(with_edge.size() >= corr.size() + 60);
}

TEST_CASE("an empty segmentation gives no correspondences, bad input throws", "[tracker][correspondences]") {
  const lct::PinholeCamera cam = make_camera();
  const lct::ModelProjection model = make_model();
  CHECK(lct::find_correspondences(model, cv::Mat::zeros(model.roi.size(), CV_8UC1), cam).empty());
  // Buffers of the wrong size or type are the caller's bug (std::logic_error),
  // not the user's input. (This test's name had a ';' that CTest cut: it
  // had not run, and expected InputError here.)
  CHECK_THROWS_BUG(lct::find_correspondences(model, cv::Mat::zeros(10, 10, CV_8UC1), cam));
  lct::ModelProjection bad = model;
  bad.points = cv::Mat::zeros(model.roi.size(), CV_32FC1);
  CHECK_THROWS_BUG(lct::find_correspondences(bad, lct::foreground_mask(model.link_id), cam));
  lct::CorrespondenceOptions opt;
  opt.sample_stride_px = 0;
  std::string why;
  CHECK_FALSE(opt.is_valid(&why));
  CHECK(why.find("sample_stride_px") != std::string::npos);
  CHECK_THROWS_AS(lct::CorrespondenceFinder(opt), lct::InputError);
}

TEST_CASE("silhouette_iou and debug images", "[tracker][correspondences]") {
  cv::Mat a = cv::Mat::zeros(50, 50, CV_8UC1), b = cv::Mat::zeros(50, 50, CV_8UC1);
  a(cv::Rect(0, 0, 20, 10)).setTo(255);
  b(cv::Rect(10, 0, 20, 10)).setTo(1);
  CHECK(lct::silhouette_iou(a, b) == Approx(100.0 / 300.0));
  CHECK(lct::silhouette_iou(a, cv::Mat::zeros(50, 50, CV_8UC1)) == 0.0);
  CHECK_THROWS_BUG(lct::silhouette_iou(a, cv::Mat::zeros(5, 5, CV_8UC1)));

  const lct::PinholeCamera cam = make_camera();
  const lct::ModelProjection model = make_model();
  const cv::Mat seg = shifted_mask(model.link_id, 3, 2);
  const auto corr = lct::find_correspondences(model, seg, cam);
  std::vector<cv::Point> seg_contour, model_contour;
  lct::mask_contour(seg, cv::Mat(), model.roi.tl(), &seg_contour);
  lct::model_contour(model.link_id, cv::Mat(), model.roi.tl(), &model_contour);
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  const cv::Mat overlay = lct::draw_overlay(image, seg_contour, model_contour, corr);
  REQUIRE(overlay.size() == image.size());
  REQUIRE(overlay.type() == CV_8UC3);
  CHECK(overlay.at<cv::Vec3b>(seg_contour.front()) == cv::Vec3b(255, 0, 255));
  CHECK(overlay.at<cv::Vec3b>(model_contour.front()) == cv::Vec3b(0, 255, 0));
  CHECK(overlay.at<cv::Vec3b>(0, 0) == cv::Vec3b(90, 90, 90));

  const cv::Mat phi = lct::signed_distance(seg);
  const cv::Mat heat = lct::phi_heatmap(phi, 10.0);
  REQUIRE(heat.type() == CV_8UC3);
  CHECK(heat.at<cv::Vec3b>(0, 0) == cv::Vec3b(255, 0, 0));  // far outside: saturated blue
  const cv::Point inner(40 + 3 + 30, 40 + 2 + 35);          // deep inside link 1, shifted
  CHECK(heat.at<cv::Vec3b>(inner) == cv::Vec3b(0, 0, 255));  // saturated red
  const cv::Point edge = seg_contour.front() - model.roi.tl();
  const cv::Vec3b e = heat.at<cv::Vec3b>(edge);
  CHECK((e == cv::Vec3b(0, 0, 0) || heat.at<cv::Vec3b>(edge - cv::Point(1, 0)) == cv::Vec3b(0, 0, 0) ||
         heat.at<cv::Vec3b>(edge - cv::Point(0, 1)) == cv::Vec3b(0, 0, 0)));
}

TEST_CASE("mask_mean_width_px: a bar's width (sqrt 2 times at 45 deg), 1.11 times a disc's radius, thin links thinner at each pyramid level",
          "[tracker][correspondences]") {
  cv::Mat bar = cv::Mat::zeros(120, 160, CV_8UC1);
  bar(cv::Rect(20, 50, 100, 8)).setTo(255);  // 8 x 100: 800 px, contour 2 * 100 + 2 * 8 - 4
  CHECK(lct::mask_mean_width_px(bar) == Approx(1600.0 / 212.0));
  // Two bars side by side apart: the same mean width.
  cv::Mat two = bar.clone();
  two(cv::Rect(20, 80, 100, 8)).setTo(255);
  CHECK(lct::mask_mean_width_px(two) == Approx(1600.0 / 212.0));
  // The same bar at 45 deg: its edges' contour pixels are 1 / sqrt(2) per
  // unit length, so it reads sqrt(2) times as wide.
  cv::Mat diagonal = cv::Mat::zeros(160, 160, CV_8UC1);
  const cv::RotatedRect rotated(cv::Point2f(80.0f, 80.0f), cv::Size2f(100.0f, 8.0f), 45.0f);
  cv::Point2f corners[4];
  rotated.points(corners);
  std::vector<cv::Point> polygon;
  for (const cv::Point2f& c : corners) polygon.emplace_back(cvRound(c.x), cvRound(c.y));
  cv::fillConvexPoly(diagonal, polygon, cv::Scalar(255));
  CHECK(lct::mask_mean_width_px(diagonal) == Approx(std::sqrt(2.0) * 8.0).epsilon(0.1));
  // Halving the image halves the width (what the pyramid's levels see).
  cv::Mat half;
  cv::resize(bar, half, cv::Size(80, 60), 0, 0, cv::INTER_NEAREST);
  CHECK(lct::mask_mean_width_px(half) == Approx(0.5 * lct::mask_mean_width_px(bar)).epsilon(0.1));
  cv::Mat disc = cv::Mat::zeros(120, 120, CV_8UC1);
  cv::circle(disc, cv::Point(60, 60), 30, cv::Scalar(255), cv::FILLED);
  // A digital disc's contour pixels number about 4 sqrt(2) r (8 r / sqrt(2)
  // per octant pair), not 2 pi r: its width is pi / (2 sqrt(2)) r = 1.11 r.
  CHECK(lct::mask_mean_width_px(disc) == Approx(M_PI / (2.0 * std::sqrt(2.0)) * 30.0).epsilon(0.02));
  // The mask's border counts as outside; nothing inside: 0.
  CHECK(lct::mask_mean_width_px(cv::Mat(4, 4, CV_8UC1, cv::Scalar(255))) == Approx(2.0 * 16.0 / 12.0));
  CHECK(lct::mask_mean_width_px(cv::Mat::zeros(10, 10, CV_8UC1)) == 0.0);
  CHECK_THROWS_BUG(lct::mask_mean_width_px(cv::Mat::zeros(10, 10, CV_32FC1)));
}

TEST_CASE("unconfirmed_gap_px: the model's unconfirmed pixels per contour pixel, one-sided", "[tracker][correspondences]") {
  cv::Mat model = cv::Mat::zeros(60, 60, CV_8UC1), observed = cv::Mat::zeros(60, 60, CV_8UC1);
  model(cv::Rect(10, 10, 20, 20)).setTo(255);
  CHECK(lct::unconfirmed_gap_px(model, model) == 0.0);
  // Observed 4 px to the right: 4 columns of 20 unconfirmed, contour 4·20 − 4.
  observed(cv::Rect(14, 10, 20, 20)).setTo(1);
  CHECK(lct::unconfirmed_gap_px(model, observed) == Approx(80.0 / 76.0));
  // One-sided: an observation larger than the model (e.g. a segmentation
  // spilling into the background) confirms every model pixel.
  observed.setTo(0);
  observed(cv::Rect(5, 5, 40, 40)).setTo(1);
  CHECK(lct::unconfirmed_gap_px(model, observed) == 0.0);
  // An unobserved model: every pixel unconfirmed (area / contour = 400 / 76).
  CHECK(lct::unconfirmed_gap_px(model, cv::Mat::zeros(60, 60, CV_8UC1)) == Approx(400.0 / 76.0));
  CHECK(lct::unconfirmed_gap_px(cv::Mat::zeros(60, 60, CV_8UC1), observed) == 0.0);  // empty model
  CHECK_THROWS_BUG(lct::unconfirmed_gap_px(model, cv::Mat::zeros(5, 5, CV_8UC1)));
  CHECK_THROWS_BUG(lct::unconfirmed_gap_px(model, cv::Mat::zeros(60, 60, CV_32FC1)));
}

TEST_CASE("contour correspondences convert to the pose solver's", "[tracker][correspondences]") {
  const lct::PinholeCamera cam = make_camera();
  const lct::ModelProjection model = make_model();
  const auto corr = lct::find_correspondences(model, shifted_mask(model.link_id, 5, 0), cam);
  REQUIRE_FALSE(corr.empty());
  std::vector<lct::Correspondence> rows(2);
  lct::append_to_solver(corr, &rows);
  REQUIRE(rows.size() == corr.size() + 2);
  for (size_t i = 0; i < corr.size(); ++i) {
    const lct::Correspondence& r = rows[i + 2];
    CHECK(r.link == corr[i].link);
    CHECK(r.p_link == corr[i].p_link);
    CHECK(r.ray_world.n == corr[i].ray_world.n);
    CHECK(r.ray_world.m == corr[i].ray_world.m);
    CHECK(r.weight == corr[i].weight);
  }
}

TEST_CASE("correspondences of a segmented cluttered frame land on the true contour", "[tracker][correspondences]") {
  // The crank of segmentation_test.cpp: model = prior 5 deg off, image segmented from it.
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const cv::Size size(640, 480);
  lct::test::CrankShape shape;
  shape.crank_center = {320.0, 340.0};
  const cv::Mat truth = lct::test::crank_mask(size, shape, 0.6);
  const cv::Mat image = lct::test::cluttered_scene(truth, 7u);
  const cv::Mat prior = lct::test::crank_mask(size, shape, 0.6 + 5.0 * kDeg, {2.0, -2.0});
  lct::ModelProjection model;
  model.roi = lct::expand_roi(cv::boundingRect(prior), lct::TrackerOptions().roi_margin_px, size);
  prior(model.roi).convertTo(model.link_id, CV_16UC1, 1.0 / 255.0);
  model.points = cv::Mat(model.roi.size(), CV_32FC3, cv::Scalar(0.01, 0.02, 0.03));
  lct::Segmenter seg;
  const lct::SegmentationResult r = seg.segment(image, lct::signed_distance(prior(model.roi)), model.roi);
  lct::PinholeCamera cam = make_camera();
  const auto corr = lct::find_correspondences(model, r.mask, cam);
  REQUIRE(corr.size() > 200);

  std::vector<cv::Point> truth_contour;
  lct::mask_contour(truth, cv::Mat(), cv::Point(0, 0), &truth_contour);
  int on_truth = 0, moved = 0;
  for (const auto& c : corr) {
    CHECK(c.link == 0);
    if (nearest_distance(truth_contour, c.image_px) <= 1.5) ++on_truth;
    if ((c.model_px - c.image_px).norm() > 1.5) ++moved;
  }
  INFO(corr.size() << " pairs, " << on_truth << " on the true contour, " << moved << " longer than 1.5 px");
  CHECK(on_truth >= 0.9 * corr.size());
  CHECK(moved >= 0.3 * corr.size());

  const char* dir = std::getenv("LCTRACK_TRACKER_DEBUG_DIR");
  if (dir != nullptr) {
    std::vector<cv::Point> model_contour;
    lct::model_contour(model.link_id, cv::Mat(), model.roi.tl(), &model_contour);
    cv::Mat big;
    cv::resize(lct::draw_overlay(image, r.contour, model_contour, corr)(model.roi), big, cv::Size(), 3.0, 3.0,
               cv::INTER_NEAREST);
    cv::imwrite(std::string(dir) + "/corr_overlay.png", big);
  }
}
