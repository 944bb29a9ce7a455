// Segmentation (eq. 8-9) on synthetic cluttered images with a known mask.
#include "tracker/segmentation.hpp"

#include <catch2/catch.hpp>

#include "tests/throws_bug.hpp"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "tests/scenes/synthetic_scene.hpp"
#include "tracker/debug.hpp"
#include "tracker/image_ops.hpp"

namespace {

using lct::test::CrankShape;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
const cv::Size kImageSize(640, 480);

/// Debug PNGs go to $LCTRACK_TRACKER_DEBUG_DIR when set.
void dump(const std::string& name, const cv::Mat& img) {
  const char* dir = std::getenv("LCTRACK_TRACKER_DEBUG_DIR");
  if (dir != nullptr) cv::imwrite(std::string(dir) + "/" + name + ".png", img);
}

struct Scene {
  CrankShape shape;
  cv::Mat truth;   // full-image ground-truth mask
  cv::Mat image;   // full image
  cv::Mat prior;   // full-image prior mask (wrong pose)
  cv::Rect roi;
};

Scene make_scene(double theta, double prior_dtheta, const cv::Point2d& prior_shift, unsigned seed) {
  Scene s;
  s.shape.crank_center = {320.0, 340.0};
  s.truth = lct::test::crank_mask(kImageSize, s.shape, theta);
  s.image = lct::test::cluttered_scene(s.truth, seed);
  s.prior = lct::test::crank_mask(kImageSize, s.shape, theta + prior_dtheta, prior_shift);
  s.roi = lct::expand_roi(cv::boundingRect(s.prior), lct::TrackerOptions().roi_margin_px, kImageSize);
  return s;
}

double mean_abs_in_band(const cv::Mat& a, const cv::Mat& b, const cv::Mat& ref, float band) {
  double sum = 0.0;
  int n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      if (std::abs(ref.at<float>(y, x)) < band) {
        sum += std::abs(a.at<float>(y, x) - b.at<float>(y, x));
        ++n;
      }
  return n == 0 ? 0.0 : sum / n;
}

}  // namespace

TEST_CASE("signed_distance: +-0.5 at the boundary, exact distances, degenerate masks", "[tracker][segmentation]") {
  cv::Mat mask = cv::Mat::zeros(40, 60, CV_8UC1);
  mask(cv::Rect(0, 0, 30, 40)).setTo(255);  // left half inside: a vertical edge between x = 29 and 30
  const cv::Mat phi = lct::signed_distance(mask);
  REQUIRE(phi.type() == CV_32FC1);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 60; ++x) {
      CHECK(phi.at<float>(y, x) == Approx(29.5 - x).margin(1e-4));
      CHECK((phi.at<float>(y, x) > 0.0f) == (mask.at<uchar>(y, x) != 0));
    }
  }
  const cv::Mat empty = lct::signed_distance(cv::Mat::zeros(10, 20, CV_8UC1));
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(empty, &lo, &hi);
  CHECK(hi == Approx(-30.0));
  CHECK(lo == Approx(-30.0));
  CHECK_THROWS_BUG(lct::signed_distance(cv::Mat::zeros(10, 10, CV_32FC1)));
}

TEST_CASE("SegmentationOptions::is_valid names the bad option", "[tracker][segmentation]") {
  lct::SegmentationOptions o;
  std::string why;
  CHECK(o.is_valid(&why));
  o.window_px = 30;
  CHECK_FALSE(o.is_valid(&why));
  CHECK(why.find("window_px") != std::string::npos);
  o = lct::SegmentationOptions();
  o.band_px = 2.0;  // < 3 eps
  CHECK_FALSE(o.is_valid(&why));
  CHECK(why.find("band_px") != std::string::npos);
  o = lct::SegmentationOptions();
  o.lambda = -1.0;
  CHECK_THROWS_AS(lct::Segmenter(o), lct::InputError);
}

TEST_CASE("segmentation from a prior 5 deg off in the crank angle reaches IoU >= 0.9 and beats the prior",
          "[tracker][segmentation]") {
  for (const double dtheta : {5.0 * kDeg, -5.0 * kDeg}) {
    const Scene s = make_scene(0.6, dtheta, {2.0, -2.0}, 7u);
    const cv::Mat phi0 = lct::signed_distance(s.prior(s.roi));
    lct::Segmenter seg;
    const lct::SegmentationResult r = seg.segment(s.image, phi0, s.roi);
    REQUIRE(r.evolved);
    REQUIRE(r.phi.size() == s.roi.size());
    REQUIRE(cv::checkRange(r.phi));
    const double iou_prior = lct::silhouette_iou(s.prior(s.roi), s.truth(s.roi));
    const double iou_seg = lct::silhouette_iou(r.mask, s.truth(s.roi));
    INFO("dtheta " << dtheta / kDeg << " deg: IoU prior " << iou_prior << ", segmented " << iou_seg);
    CHECK(iou_seg >= 0.9);
    CHECK(iou_seg > iou_prior + 0.05);
    // Φ is a signed distance near the zero level (|∇Φ| ≈ 1) and saturated beyond the band.
    const float far = static_cast<float>(std::ceil(seg.options().band_px));
    int near_zero = 0, unit_gradient = 0;
    for (int y = 1; y + 1 < r.phi.rows; ++y) {
      for (int x = 1; x + 1 < r.phi.cols; ++x) {
        const float v = r.phi.at<float>(y, x);
        REQUIRE(std::abs(v) <= far);
        REQUIRE((v > 0.0f) == (r.mask.at<uchar>(y, x) == 255));
        if (std::abs(v) >= 3.0f) continue;
        const float gx = 0.5f * (r.phi.at<float>(y, x + 1) - r.phi.at<float>(y, x - 1));
        const float gy = 0.5f * (r.phi.at<float>(y + 1, x) - r.phi.at<float>(y - 1, x));
        ++near_zero;
        if (std::abs(std::hypot(gx, gy) - 1.0f) < 0.25f) ++unit_gradient;
      }
    }
    INFO("pixels with |phi| < 3: " << near_zero << ", with |grad phi| within 0.25 of 1: " << unit_gradient);
    CHECK(unit_gradient >= 0.9 * near_zero);
    // Every contour pixel is an inside pixel of the mask, in full-image coordinates.
    REQUIRE_FALSE(r.contour.empty());
    for (const cv::Point& p : r.contour) REQUIRE(r.mask.at<uchar>(p - s.roi.tl()) == 255);

    std::vector<cv::Point> prior_contour;
    lct::mask_contour(s.prior(s.roi), cv::Mat(), s.roi.tl(), &prior_contour);
    const std::string tag = dtheta > 0 ? "seg_plus5" : "seg_minus5";
    cv::Mat overlay = lct::draw_overlay(s.image, r.contour, prior_contour, {})(s.roi), big;
    cv::resize(overlay, big, cv::Size(), 3.0, 3.0, cv::INTER_NEAREST);
    dump(tag + "_overlay", big);
    cv::resize(lct::phi_heatmap(r.phi, seg.options().band_px), big, cv::Size(), 3.0, 3.0, cv::INTER_NEAREST);
    dump(tag + "_phi", big);
  }
}

TEST_CASE("segmentation beats a 5 deg prior over crank angles and clutter seeds", "[tracker][segmentation]") {
  lct::Segmenter seg;
  lct::SegmentationResult r;
  for (const double theta : {0.6, 2.0, 3.5, 5.0}) {
    for (const unsigned seed : {1u, 2u}) {
      for (const double dtheta : {5.0 * kDeg, -5.0 * kDeg}) {
        const Scene s = make_scene(theta, dtheta, {2.0, -2.0}, seed);
        seg.segment(s.image, lct::signed_distance(s.prior(s.roi)), s.roi, &r);
        const double iou_prior = lct::silhouette_iou(s.prior(s.roi), s.truth(s.roi));
        const double iou_seg = lct::silhouette_iou(r.mask, s.truth(s.roi));
        INFO("theta " << theta << " seed " << seed << " dtheta " << dtheta / kDeg << ": IoU prior " << iou_prior
                      << ", segmented " << iou_seg);
        CHECK(iou_seg >= 0.9);
        CHECK(iou_seg > iou_prior);
      }
    }
  }
}

TEST_CASE("re-initialisation moves no pixel across the zero level", "[tracker][segmentation]") {
  // Every pixel ignored (no data term), no length or prior term: each
  // descent step is the identity, so the mask is what the
  // re-initialisations leave of Φ0's signs.
  lct::SegmentationOptions o;
  o.nu = 0.0;
  o.lambda = 0.0;
  o.iterations = 2;
  o.reinit_every = 1;
  lct::Segmenter seg(o);
  const cv::Rect roi(0, 0, 40, 40);
  cv::Mat phi0(roi.size(), CV_32FC1);
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x) phi0.at<float>(y, x) = 10.5f - static_cast<float>(x);
  // An inside pixel barely inside, next to an outside one far out: the
  // outside pixel's crossing (t = 2 / (2 + 1e-7) = 1 in float) lands on the
  // inside pixel's centre, which then has a crossing at distance 0.
  phi0.at<float>(20, 10) = 1e-7f;
  phi0.at<float>(20, 11) = -2.0f;
  const cv::Mat image(roi.size(), CV_8UC3, cv::Scalar(90, 120, 150));
  const cv::Mat ignore(roi.size(), CV_8UC1, cv::Scalar(255));
  for (const bool finish : {true, false}) {
    CAPTURE(finish);
    lct::SegmentationResult r;
    seg.segment(image, phi0, roi, &r, ignore, -1, false, finish);
    REQUIRE(r.evolved);
    CHECK(cv::countNonZero(r.mask != (phi0 > 0.0f)) == 0);
    CHECK(r.phi.at<float>(20, 10) > 0.0f);
  }
}

TEST_CASE("an unfinished segmentation has the finished one's mask and contour, and finishes to the bit", "[tracker][segmentation]") {
  const Scene s = make_scene(1.2, 5.0 * kDeg, {3.0, -2.0}, 13u);
  const cv::Mat phi0 = lct::signed_distance(s.prior(s.roi));
  lct::Segmenter seg;
  // 20 steps, re-initialised every 2 (far) or every 4 (near): the last
  // step is a re-initialisation step of both schedules.
  for (const bool near : {false, true}) {
    CAPTURE(near);
    lct::SegmentationResult done, open, other;
    seg.segment(s.image, phi0, s.roi, &done, cv::Mat(), -1, near);
    CHECK(done.distance);
    seg.segment(s.image, phi0, s.roi, &open, cv::Mat(), -1, near, /*finish=*/false);
    REQUIRE(open.evolved);
    CHECK_FALSE(open.distance);
    CHECK(cv::countNonZero(open.mask != done.mask) == 0);
    CHECK(open.contour == done.contour);
    CHECK(cv::norm(open.phi, done.phi, cv::NORM_INF) > 0.0);  // not yet a distance beyond the band
    seg.finish_distance(&open);
    CHECK(open.distance);
    CHECK(cv::norm(open.phi, done.phi, cv::NORM_INF) == 0.0);
    seg.finish_distance(&open);  // finished: left alone
    CHECK(cv::norm(open.phi, done.phi, cv::NORM_INF) == 0.0);
    // Only the last call's result can be finished.
    seg.segment(s.image, phi0, s.roi, &open, cv::Mat(), -1, near, false);
    seg.segment(s.image, phi0, s.roi, &other, cv::Mat(), -1, near, false);
    CHECK_THROWS_BUG(seg.finish_distance(&open));
    seg.finish_distance(&other);
    CHECK(cv::norm(other.phi, done.phi, cv::NORM_INF) == 0.0);
  }
}

TEST_CASE("segmentation is deterministic and reuses its buffers", "[tracker][segmentation]") {
  const Scene s = make_scene(1.2, 5.0 * kDeg, {0.0, 0.0}, 11u);
  const cv::Mat phi0 = lct::signed_distance(s.prior(s.roi));
  lct::Segmenter seg;
  lct::SegmentationResult a, b;
  seg.segment(s.image, phi0, s.roi, &a);
  const float* phi_data = a.phi.ptr<float>();
  const cv::Mat first = a.phi.clone();
  seg.segment(s.image, phi0, s.roi, &a);
  CHECK(a.phi.ptr<float>() == phi_data);  // same buffer, no reallocation
  CHECK(cv::norm(a.phi, first, cv::NORM_INF) == 0.0);
  seg.segment(s.image, phi0, s.roi, &b);
  CHECK(cv::norm(a.phi, b.phi, cv::NORM_INF) == 0.0);
  CHECK(lct::silhouette_iou(a.mask, s.truth(s.roi)) >= 0.9);
}

TEST_CASE("an empty prior returns an empty result without NaN", "[tracker][segmentation]") {
  const Scene s = make_scene(0.6, 0.0, {0.0, 0.0}, 3u);
  const cv::Rect roi(100, 100, 200, 200);
  const cv::Mat phi0 = lct::signed_distance(cv::Mat::zeros(roi.size(), CV_8UC1));
  lct::Segmenter seg;
  const lct::SegmentationResult r = seg.segment(s.image, phi0, roi);
  CHECK_FALSE(r.evolved);
  CHECK(r.steps == 0);
  CHECK(cv::countNonZero(r.mask) == 0);
  CHECK(r.contour.empty());
  CHECK(cv::checkRange(r.phi));
  CHECK(lct::silhouette_iou(r.mask, r.mask) == 0.0);
}

TEST_CASE("a large lambda keeps phi at phi0, the paper's lambda lets the data move it", "[tracker][segmentation]") {
  const Scene s = make_scene(0.6, 5.0 * kDeg, {2.0, -2.0}, 7u);
  const cv::Mat prior = s.prior(s.roi);
  const cv::Mat phi0 = lct::signed_distance(prior);
  lct::SegmentationOptions strong;
  strong.lambda = 50.0;
  lct::Segmenter seg_strong(strong);
  const lct::SegmentationResult r = seg_strong.segment(s.image, phi0, s.roi);
  const double iou_to_prior = lct::silhouette_iou(r.mask, prior);
  const double drift = mean_abs_in_band(r.phi, phi0, phi0, 3.0f);
  INFO("lambda 50: IoU to prior " << iou_to_prior << ", mean |phi - phi0| " << drift << " px");
  CHECK(iou_to_prior >= 0.995);
  CHECK(drift < 0.1);

  lct::Segmenter seg_paper;
  const lct::SegmentationResult q = seg_paper.segment(s.image, phi0, s.roi);
  const double drift_paper = mean_abs_in_band(q.phi, phi0, phi0, 3.0f);
  INFO("lambda 0.05: mean |phi - phi0| " << drift_paper << " px");
  CHECK(drift_paper > 10.0 * drift);
  CHECK(lct::silhouette_iou(q.mask, prior) < 0.95);
}

TEST_CASE("ignored pixels carry no data term", "[tracker][segmentation]") {
  // The prior is shifted 6 px to the right: on the left flank the data pulls
  // the contour outwards. Ignoring a strip there keeps it at the prior.
  const Scene s = make_scene(0.6, 0.0, {6.0, 0.0}, 5u);
  const cv::Mat prior = s.prior(s.roi);
  const cv::Mat truth = s.truth(s.roi);
  const cv::Mat phi0 = lct::signed_distance(prior);
  cv::Mat ignore = cv::Mat::zeros(s.roi.size(), CV_8UC1);
  const cv::Rect strip(0, 0, s.roi.width / 2, s.roi.height);
  ignore(strip).setTo(255);
  cv::Mat missed;  // truly inside, outside the prior, in the strip
  cv::bitwise_and(truth, ~prior, missed);
  cv::bitwise_and(missed, ignore, missed);
  const int n_missed = cv::countNonZero(missed);
  REQUIRE(n_missed > 200);

  lct::Segmenter seg;
  const lct::SegmentationResult free = seg.segment(s.image, phi0, s.roi);
  const lct::SegmentationResult held = seg.segment(s.image, phi0, s.roi, ignore);
  cv::Mat got_free, got_held;
  cv::bitwise_and(free.mask, missed, got_free);
  cv::bitwise_and(held.mask, missed, got_held);
  INFO("missed pixels " << n_missed << ": recovered without ignore " << cv::countNonZero(got_free)
                        << ", with ignore " << cv::countNonZero(got_held));
  CHECK(cv::countNonZero(got_free) > 0.8 * n_missed);
  CHECK(cv::countNonZero(got_held) < 0.1 * n_missed);
}

TEST_CASE("bad segmentation input: wrong types and sizes are bugs, a non-finite prior is bad input",
          "[tracker][segmentation]") {
  const Scene s = make_scene(0.6, 0.0, {0.0, 0.0}, 3u);
  const cv::Mat phi0 = lct::signed_distance(s.prior(s.roi));
  lct::Segmenter seg;
  cv::Mat gray;
  cv::cvtColor(s.image, gray, cv::COLOR_BGR2GRAY);
  CHECK_THROWS_BUG(seg.segment(gray, phi0, s.roi));
  CHECK_THROWS_BUG(seg.segment(s.image, phi0, cv::Rect(600, 400, 100, 100)));
  CHECK_THROWS_BUG(seg.segment(s.image, phi0(cv::Rect(0, 0, 10, 10)).clone(), s.roi));
  cv::Mat bad = phi0.clone();
  bad.at<float>(3, 3) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(seg.segment(s.image, bad, s.roi), lct::InputError);
  CHECK_THROWS_BUG(seg.segment(s.image, phi0, s.roi, cv::Mat::zeros(5, 5, CV_8UC1)));
}
