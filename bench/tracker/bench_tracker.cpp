// Segmentation and correspondences of one camera on a 640x480 cluttered frame.
// Run: bench_tracker --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/scenes/synthetic_scene.hpp"
#include "tracker/correspondences.hpp"
#include "scenarios/frame_io.hpp"
#include "tracker/image_ops.hpp"
#include "tracker/segmentation.hpp"

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Frame {
  cv::Mat truth, image, prior;
  cv::Rect roi;
};

enum class RoiKind {
  kModel,      ///< the prior's bounding box + roi_margin_px (118x281 px here)
  kSquare200,  ///< a 200x200 px square centred on the prior (the object crosses its border)
  kFullImage,  ///< the whole 640x480 frame
};

/// The crank at 0.6 rad; prior 5 deg off and shifted (2, -2) px.
Frame make_frame(RoiKind kind) {
  Frame f;
  const cv::Size size(640, 480);
  lct::test::CrankShape shape;
  shape.crank_center = {320.0, 340.0};
  f.truth = lct::test::crank_mask(size, shape, 0.6);
  f.image = lct::test::cluttered_scene(f.truth, 7u);
  f.prior = lct::test::crank_mask(size, shape, 0.6 + 5.0 * kDeg, {2.0, -2.0});
  const cv::Rect bbox = cv::boundingRect(f.prior);
  switch (kind) {
    case RoiKind::kModel:
      f.roi = lct::expand_roi(bbox, lct::TrackerOptions().roi_margin_px, size);
      break;
    case RoiKind::kSquare200:
      f.roi = cv::Rect(bbox.x + bbox.width / 2 - 100, bbox.y + bbox.height / 2 - 100, 200, 200);
      break;
    case RoiKind::kFullImage:
      f.roi = cv::Rect(0, 0, size.width, size.height);
      break;
  }
  return f;
}

/// One segmentation of `kind`'s ROI; `steps`, `near` and `finish` as
/// Segmenter::segment takes them (the defaults: a start from far, Φ finished).
void segment(benchmark::State& state, RoiKind kind, int steps = -1, bool near = false, bool finish = true) {
  const Frame f = make_frame(kind);
  const cv::Mat phi0 = lct::signed_distance(f.prior(f.roi));
  lct::Segmenter seg;
  lct::SegmentationResult r;
  seg.segment(f.image, phi0, f.roi, &r, cv::Mat(), steps, near, finish);  // warm-up: buffers sized
  for (auto _ : state) {
    seg.segment(f.image, phi0, f.roi, &r, cv::Mat(), steps, near, finish);
    benchmark::DoNotOptimize(r.phi.data);
  }
  state.counters["roi_px"] = static_cast<double>(f.roi.area());
  state.counters["iou"] = lct::silhouette_iou(r.mask, f.truth(f.roi));
}

/// A tracker round from the frame's prediction: near_iterations steps on
/// the near schedule, Φ finished (the debug output's) or not (the tracker's).
void segment_near(benchmark::State& state, bool finish) {
  segment(state, RoiKind::kModel, lct::SegmentationOptions().near_iterations, true, finish);
}

void BM_SegmentRoi(benchmark::State& state) { segment(state, RoiKind::kModel); }
void BM_SegmentRoiNearFinished(benchmark::State& state) { segment_near(state, true); }
void BM_SegmentRoiNearUnfinished(benchmark::State& state) { segment_near(state, false); }
void BM_SegmentRoi200(benchmark::State& state) { segment(state, RoiKind::kSquare200); }
void BM_SegmentFullImage(benchmark::State& state) { segment(state, RoiKind::kFullImage); }

/// Φ0 from the projected silhouette: the signed distance of the ROI mask.
void BM_SignedDistanceRoi(benchmark::State& state) {
  const Frame f = make_frame(RoiKind::kModel);
  const cv::Mat prior = f.prior(f.roi).clone();
  for (auto _ : state) {
    cv::Mat phi0 = lct::signed_distance(prior);
    benchmark::DoNotOptimize(phi0.data);
  }
}

void BM_CorrespondencesRoi(benchmark::State& state) {
  const Frame f = make_frame(RoiKind::kModel);
  lct::ModelProjection model;
  model.roi = f.roi;
  f.prior(f.roi).convertTo(model.link_id, CV_16UC1, 1.0 / 255.0);
  model.points.create(f.roi.size(), CV_32FC3);
  model.points.setTo(cv::Scalar(0.01, 0.02, 0.03));
  lct::PinholeCamera cam;
  cam.K << 520.0, 0.0, 319.5, 0.0, 520.0, 239.5, 0.0, 0.0, 1.0;
  cam.width = 640;
  cam.height = 480;
  lct::Segmenter seg;
  const lct::SegmentationResult r = seg.segment(f.image, lct::signed_distance(f.prior(f.roi)), f.roi);
  lct::CorrespondenceFinder finder;
  std::vector<lct::ContourCorrespondence> out;
  finder.find(model, r.mask, cam, &out);
  for (auto _ : state) {
    finder.find(model, r.mask, cam, &out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["pairs"] = static_cast<double>(out.size());
}

/// A cluttered 640x480 colour frame as a PNG file, written once.
const std::filesystem::path& frame_png() {
  static const std::filesystem::path file = [] {
    const std::filesystem::path p = std::filesystem::temp_directory_path() / "lctrack_bench_frame.png";
    cv::imwrite(p.string(), make_frame(RoiKind::kFullImage).image);
    return p;
  }();
  return file;
}

/// The tracker's frame reader: the file read once, its PNG header checked, decoded.
void BM_ReadColourFrame(benchmark::State& state) {
  const std::filesystem::path& file = frame_png();
  for (auto _ : state) benchmark::DoNotOptimize(lct::read_colour_frame(file, cv::Size(640, 480)).data);
}

/// What the reader did before: cv::imread of the file.
void BM_Imread(benchmark::State& state) {
  const std::filesystem::path& file = frame_png();
  for (auto _ : state) benchmark::DoNotOptimize(cv::imread(file.string(), cv::IMREAD_UNCHANGED).data);
}

}  // namespace

BENCHMARK(BM_ReadColourFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Imread)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentRoi)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentRoiNearFinished)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentRoiNearUnfinished)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentRoi200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentFullImage)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SignedDistanceRoi)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CorrespondencesRoi)->Unit(benchmark::kMillisecond);
