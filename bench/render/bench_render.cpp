/// Renderer benchmarks on the seed piston scenario (scenarios/piston: its
/// meshes, cameras and ground-truth motion) and on a generated piston-like
/// mesh set: an engine block
/// (static occluder: an open box and a cylinder liner), crankshaft, crank
/// web, crank pin, connecting rod (shank, big and small end), piston and
/// wrist pin; 3,068 triangles in all, about 17 cm across, seen from 0.5 m by
/// a 640×480 camera (fx = fy = 600 px). The crank turns between iterations.
///
/// Run: LP_NUM_THREADS=2 build/bench/render/bench_render
///        --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <stdexcept>

#include "core/kinematics.hpp"
#include "render/mesh_topology.hpp"
#include "render/renderer.hpp"
#include "scenarios/ground_truth.hpp"
#include "tests/scenes/seed_scenes.hpp"
#include "tests/scenes/test_scenes.hpp"

using namespace lct;
using namespace lct::render;
using namespace lct::render::test;

namespace {

TriMesh placed(TriMesh mesh, const SE3& T, const Eigen::Vector3f& color) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (auto& p : mesh.positions) p = R * p + t;
  for (auto& n : mesh.normals) n = R * n;
  mesh.base_color = color;
  return mesh;
}

/// The piston engine's links in their own frames and its pose at crank angle
/// `angle` (rad). Crank axis is the world x axis; the cylinder points up (-y).
struct Engine {
  std::vector<LinkModel> links;
  std::vector<SE3> poses(double angle) const {
    constexpr double kCrank = 0.03;  // crank radius, m
    constexpr double kRod = 0.09;    // rod length, m
    const Vec3 pin(0.0, -kCrank * std::cos(angle), kCrank * std::sin(angle));
    const double piston_y =
        pin.y() - std::sqrt(kRod * kRod - pin.z() * pin.z());  // wrist pin on the axis
    const Vec3 wrist(0.0, piston_y, 0.0);
    const double rod_angle = std::atan2(wrist.z() - pin.z(), -(wrist.y() - pin.y()));
    std::vector<SE3> T;
    T.push_back(SE3::Identity());                                                 // block
    T.push_back(pose(Eigen::AngleAxisd(angle, Vec3::UnitX()).toRotationMatrix(),  // crank
                     Vec3::Zero()));
    T.push_back(pose(Eigen::AngleAxisd(rod_angle, Vec3::UnitX()).toRotationMatrix(), pin));
    T.push_back(pose(Mat3::Identity(), wrist));  // piston
    return T;
  }
};

Engine make_engine() {
  const Eigen::Vector3f white(0.85f, 0.85f, 0.85f);
  const Eigen::Vector3f black(0.05f, 0.05f, 0.05f);
  const Mat3 along_x = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  const Mat3 along_y = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  Engine engine;
  // Block: floor, back and two side walls (the front is cut open), a liner.
  LinkModel block{{}, LinkRole::kStaticOccluder, {}};
  block.meshes.push_back(placed(make_box({0.17f, 0.01f, 0.12f}), pose(Mat3::Identity(), {0, 0.06, 0}), white));
  block.meshes.push_back(placed(make_box({0.17f, 0.2f, 0.01f}), pose(Mat3::Identity(), {0, -0.04, 0.06}), white));
  block.meshes.push_back(placed(make_box({0.01f, 0.2f, 0.12f}), pose(Mat3::Identity(), {-0.085, -0.04, 0}), white));
  block.meshes.push_back(placed(make_box({0.01f, 0.2f, 0.12f}), pose(Mat3::Identity(), {0.085, -0.04, 0}), white));
  block.meshes.push_back(placed(make_cylinder(0.036f, 0.06f, 128), pose(along_y, {0.05, -0.11, 0.02}), white));
  // Crank: shaft along x, a web disc and the pin at the crank radius.
  LinkModel crank{{}, LinkRole::kTracked, {}};
  crank.meshes.push_back(placed(make_cylinder(0.01f, 0.16f, 64), pose(along_x, {0, 0, 0}), black));
  crank.meshes.push_back(placed(make_cylinder(0.045f, 0.012f, 128), pose(along_x, {0.02, 0, 0}), black));
  crank.meshes.push_back(placed(make_cylinder(0.008f, 0.03f, 64), pose(along_x, {0, -0.03, 0}), black));
  // Rod: shank along -y from the crank pin, big and small end eyes.
  LinkModel rod{{}, LinkRole::kTracked, {}};
  rod.meshes.push_back(placed(make_box({0.012f, 0.09f, 0.008f}), pose(Mat3::Identity(), {0, -0.045, 0}), black));
  rod.meshes.push_back(placed(make_cylinder(0.016f, 0.014f, 96), pose(along_x, {0, 0, 0}), black));
  rod.meshes.push_back(placed(make_cylinder(0.01f, 0.014f, 64), pose(along_x, {0, -0.09, 0}), black));
  // Piston: a cylinder along y above the wrist pin, and the wrist pin.
  LinkModel piston{{}, LinkRole::kTracked, {}};
  piston.meshes.push_back(placed(make_cylinder(0.034f, 0.05f, 160), pose(along_y, {0, -0.015, 0}), black));
  piston.meshes.push_back(placed(make_cylinder(0.006f, 0.06f, 48), pose(along_x, {0, 0, 0}), black));
  engine.links = {block, crank, rod, piston};
  return engine;
}

std::size_t triangles(const Engine& engine) {
  std::size_t n = 0;
  for (const auto& link : engine.links) {
    for (const auto& mesh : link.meshes) n += mesh.num_triangles();
  }
  return n;
}

/// Camera 0 half a metre in front of the engine, slightly above, looking at it.
PinholeCamera camera(double baseline_m) {
  const Mat3 R_cam_world = Eigen::AngleAxisd(-0.25, Vec3::UnitX()).toRotationMatrix();
  const Vec3 centre_world(baseline_m, -0.16, -0.5);
  return make_camera(640, 480, 600.0, 319.5, 239.5,
                     pose(R_cam_world, -(R_cam_world * centre_world)));
}

struct Fixture {
  Renderer renderer{640, 480};
  Engine engine = make_engine();
  Fixture() { renderer.set_links(engine.links); }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

RenderRequest all_buffers() {
  RenderRequest r;
  r.color = r.ids = r.depth = r.points = true;
  return r;
}

/// Bounding rectangle of the non-zero pixels of a CV_16UC1 id image.
cv::Rect silhouette_box(const cv::Mat& ids) {
  int x0 = ids.cols, y0 = ids.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < ids.rows; ++y) {
    for (int x = 0; x < ids.cols; ++x) {
      if (ids.at<std::uint16_t>(y, x) == 0) continue;
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  }
  if (x1 < 0) throw std::runtime_error("bench_render: nothing rendered");
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

void check(const RenderOutput& out) {
  if (cv::countNonZero(out.ids) == 0) throw std::runtime_error("bench_render: nothing rendered");
}

/// All four buffers of one camera into a RenderOutput reused every frame.
void BM_AllBuffers640x480(benchmark::State& state) {
  Fixture& f = fixture();
  const PinholeCamera cam = camera(0.0);
  const RenderRequest request = all_buffers();
  RenderOutput out;
  double angle = 0.0;
  check(f.renderer.render(cam, f.engine.poses(angle), request));
  for (auto _ : state) {
    f.renderer.render(cam, f.engine.poses(angle), request, out);
    benchmark::DoNotOptimize(out.ids.data);
    angle += 0.05;
  }
  state.counters["triangles"] = static_cast<double>(triangles(f.engine));
}
BENCHMARK(BM_AllBuffers640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same with a fresh RenderOutput per call (the returning overload).
void BM_AllBuffers640x480FreshOutput(benchmark::State& state) {
  Fixture& f = fixture();
  const PinholeCamera cam = camera(0.0);
  const RenderRequest request = all_buffers();
  double angle = 0.0;
  for (auto _ : state) {
    RenderOutput out = f.renderer.render(cam, f.engine.poses(angle), request);
    benchmark::DoNotOptimize(out.ids.data);
    angle += 0.05;
  }
}
BENCHMARK(BM_AllBuffers640x480FreshOutput)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Both cameras of a 12 cm stereo rig, all buffers, one reused output each.
void BM_StereoPairAllBuffers(benchmark::State& state) {
  Fixture& f = fixture();
  const PinholeCamera cam0 = camera(0.0);
  const PinholeCamera cam1 = camera(0.12);
  const RenderRequest request = all_buffers();
  RenderOutput out0;
  RenderOutput out1;
  double angle = 0.0;
  check(f.renderer.render(cam1, f.engine.poses(angle), request));
  for (auto _ : state) {
    const auto T = f.engine.poses(angle);
    f.renderer.render(cam0, T, request, out0);
    f.renderer.render(cam1, T, request, out1);
    benchmark::DoNotOptimize(out0.ids.data);
    benchmark::DoNotOptimize(out1.ids.data);
    angle += 0.05;
  }
}
BENCHMARK(BM_StereoPairAllBuffers)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The tracker's call: ids, depth and points of the tracked links only, in a
/// window of the projected model plus a 20 px margin.
void BM_TrackerRoiIdsDepthPoints(benchmark::State& state) {
  Fixture& f = fixture();
  const PinholeCamera cam = camera(0.0);
  RenderRequest probe;
  probe.color = false;
  probe.depth = false;
  const cv::Rect box = silhouette_box(f.renderer.render(cam, f.engine.poses(0.0), probe).ids);
  RenderRequest request;
  request.color = false;
  request.points = true;
  request.tracked_ids_only = true;
  request.roi = cv::Rect(box.x - 20, box.y - 20, box.width + 40, box.height + 40) &
                cv::Rect(0, 0, cam.width, cam.height);
  RenderOutput out;
  double angle = 0.0;
  for (auto _ : state) {
    f.renderer.render(cam, f.engine.poses(angle), request, out);
    benchmark::DoNotOptimize(out.ids.data);
    angle += 0.05;
  }
  state.counters["roi_px"] = static_cast<double>(request.roi.area());
}
BENCHMARK(BM_TrackerRoiIdsDepthPoints)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same tracker buffers over the whole image, for comparison with the ROI.
void BM_TrackerFullIdsDepthPoints(benchmark::State& state) {
  Fixture& f = fixture();
  const PinholeCamera cam = camera(0.0);
  RenderRequest request;
  request.color = false;
  request.points = true;
  request.tracked_ids_only = true;
  RenderOutput out;
  double angle = 0.0;
  for (auto _ : state) {
    f.renderer.render(cam, f.engine.poses(angle), request, out);
    benchmark::DoNotOptimize(out.ids.data);
    angle += 0.05;
  }
}
BENCHMARK(BM_TrackerFullIdsDepthPoints)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The seed piston scenario as the synthesizer renders it: its committed
/// meshes and stereo cameras, the link poses of its ground-truth frames
/// (precomputed, so that assembly is not timed), all four buffers.
struct SeedPiston {
  SeedScene seed = load_seed_scene("piston");
  Renderer renderer{seed.max_width, seed.max_height};
  std::vector<std::vector<SE3>> link_poses;
  std::size_t triangles = 0;
  SeedPiston() {
    renderer.set_links(seed.links);
    for (const LinkModel& link : seed.links) {
      for (const TriMesh& mesh : link.meshes) triangles += mesh.num_triangles();
    }
    const Scenario& scenario = seed.scenario;
    ChainData data = make_chain_data(scenario.mechanism);
    for (int f = 0; f < scenario.motion.frames; ++f) {
      forward_kinematics(scenario.mechanism, ground_truth_state(scenario, f), data);
      link_poses.push_back(data.T_world_link);
    }
    if (link_poses.empty() || scenario.cameras.empty()) {
      throw std::runtime_error("bench_render: the piston scenario has no frames or cameras");
    }
  }
};

SeedPiston& seed_piston() {
  static SeedPiston p;
  return p;
}

void BM_SeedPistonAllBuffers(benchmark::State& state) {
  SeedPiston& p = seed_piston();
  const int num_cameras = static_cast<int>(state.range(0));
  if (num_cameras > static_cast<int>(p.seed.scenario.cameras.size())) {
    state.SkipWithError("the piston scenario has fewer cameras");
    return;
  }
  const RenderRequest request = all_buffers();
  std::vector<RenderOutput> out(static_cast<std::size_t>(num_cameras));
  check(p.renderer.render(p.seed.scenario.cameras[0].camera, p.link_poses[0], request));
  std::size_t frame = 0;
  for (auto _ : state) {
    for (int c = 0; c < num_cameras; ++c) {
      p.renderer.render(p.seed.scenario.cameras[c].camera, p.link_poses[frame], request, out[c]);
      benchmark::DoNotOptimize(out[c].ids.data);
    }
    frame = (frame + 1) % p.link_poses.size();
  }
  state.counters["triangles"] = static_cast<double>(p.triangles);
  state.counters["width"] = p.seed.scenario.cameras[0].camera.width;
  state.counters["height"] = p.seed.scenario.cameras[0].camera.height;
}
BENCHMARK(BM_SeedPistonAllBuffers)->Arg(1)->Arg(2)->ArgName("cameras")->Unit(benchmark::kMillisecond)->UseRealTime();

/// Peak resident set size of this process, bytes (VmHWM).
double peak_rss_bytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return 1024.0 * std::stod(line.substr(6));
  }
  return 0.0;
}

/// The upload-time check of whether a mesh may be back-face culled, on a
/// closed cylinder of 4·segments triangles (flat caps, split crease
/// vertices). peak_rss_per_triangle: growth of the process's peak RSS during
/// the first call, bytes per triangle (the mesh itself takes 36); measured
/// once per size, as later repetitions no longer raise the peak, and
/// meaningful for the largest size (the smaller ones fit under the peak the
/// process had already reached).
void BM_IsClosedOutward(benchmark::State& state) {
  const TriMesh mesh = make_cylinder(0.1f, 0.3f, static_cast<int>(state.range(0)));
  static std::map<std::int64_t, double> growth_of_size;
  if (growth_of_size.count(state.range(0)) == 0) {
    const double before = peak_rss_bytes();
    const bool closed = is_closed_outward(mesh);
    growth_of_size[state.range(0)] = peak_rss_bytes() - before;
    if (!closed) {
      state.SkipWithError("the cylinder should be closed");
      return;
    }
  }
  const double growth = growth_of_size[state.range(0)];
  for (auto _ : state) benchmark::DoNotOptimize(is_closed_outward(mesh));
  state.counters["triangles"] = static_cast<double>(mesh.num_triangles());
  state.counters["peak_rss_per_triangle"] = growth / static_cast<double>(mesh.num_triangles());
}
BENCHMARK(BM_IsClosedOutward)->Arg(2500)->Arg(25000)->Arg(250000)->Unit(benchmark::kMillisecond);

}  // namespace
