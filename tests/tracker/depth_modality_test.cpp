// The depth modality: its point-to-plane rows against finite differences and
// a pose solve, and the tracker with depth rendered from the truth (which
// the test knows; the tracker is given the images and the depth only).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/kinematics.hpp"
#include "core/se3.hpp"
#include "scenarios/ground_truth.hpp"
#include "tests/core/test_mechanisms.hpp"
#include "tests/tracker/test_sequences.hpp"
#include "tracker/depth_modality.hpp"
#include "tracker/tracker.hpp"

namespace lct {
namespace {

/// Pairs on the three visible faces of a 6 × 4 × 3 cm box at T_true: the
/// measured point lies on the face's plane, slid along it by up to 5 mm
/// (point-to-plane rows do not see that), plus `noise_m` along the normal.
std::vector<DepthPair> box_pairs(const SE3& T_true, std::mt19937& rng, int per_face, double noise_m) {
  const Vec3 half(0.03, 0.02, 0.015);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<DepthPair> out;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < per_face; ++i) {
      DepthPair p;
      p.link = 0;
      p.n_link = Vec3::Unit(axis);
      p.p_link = Vec3(u(rng) * half.x(), u(rng) * half.y(), u(rng) * half.z());
      p.p_link[axis] = half[axis];
      Vec3 slide = Vec3(u(rng), u(rng), u(rng)) * 0.005;
      slide[axis] = noise_m * g(rng);
      p.q_world = T_true * (p.p_link + slide);
      out.push_back(p);
    }
  }
  return out;
}

TEST_CASE("depth rows: the normal equations match finite differences of the cost, the normal turning with the link",
          "[tracker][depth]") {
  std::mt19937 rng(7);
  const SE3 T = test::random_pose(rng, 0.8, 0.3);
  std::vector<DepthPair> pairs = box_pairs(test::random_pose(rng, 0.05, 0.01) * T, rng, 1, 0.002);
  for (const double tau : {0.0, 0.3})
  for (const DepthPair& one : pairs) {
    const std::vector<DepthPair> single{one};
    DepthBlock block;
    block.set(&single, 2.5, tau, RobustLoss::kNone, 0.003);
    ChainData data;
    data.T_world_link = {T};
    const double cost = block.evaluate(data, true);
    REQUIRE(cost > 0.0);
    LinkSystem system;
    system.reset(1);
    block.linearize(data, system);
    // cost = s r², g = s r J: g = ½ ∇cost (central differences in the world twist).
    Vec6 grad;
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Twist d = Twist::Zero();
      d[i] = h;
      data.T_world_link = {exp_se3(d) * T};
      const double plus = block.evaluate(data, false);
      data.T_world_link = {exp_se3(-d) * T};
      const double minus = block.evaluate(data, false);
      grad[i] = (plus - minus) / (2.0 * h);
    }
    const LinkNormalEquations& eq = system.link(0);
    CHECK((eq.g - 0.5 * grad).norm() <= 1e-6 * grad.norm() + 1e-12);
    // The plane row alone: H = s JᵀJ = g gᵀ / cost.
    if (tau == 0.0) CHECK((eq.H - eq.g * eq.g.transpose() / cost).norm() <= 1e-9 * eq.H.norm());
  }
}

TEST_CASE("depth rows alone recover a free body's pose, sliding along its faces", "[tracker][depth]") {
  Mechanism body;
  body.name = "box";
  body.links.push_back(Link{"box", -1, SE3::Identity(), LinkRole::kTracked});
  std::mt19937 rng(11);
  const SE3 T_true = test::random_pose(rng, 1.0, 0.4);
  const std::vector<DepthPair> pairs = box_pairs(T_true, rng, 40, 0.0);
  DepthBlock block;
  block.set(&pairs, 1.0, 0.0, RobustLoss::kHuber, 0.003);
  State s;
  s.T_world_base = exp_se3((Twist() << 0.05, -0.04, 0.03, 0.006, -0.004, 0.005).finished()) * T_true;
  s.theta = VecX::Zero(0);
  PoseSolver solver(body);
  SolverOptions opt;
  opt.max_iterations = 30;
  const std::vector<ResidualBlock*> blocks{&block};
  const SolverSummary summary = solver.solve(opt, blocks, s);
  INFO(summary.brief_report());
  REQUIRE(summary.usable);
  CHECK((s.T_world_base.translation() - T_true.translation()).norm() < 1e-7);
  CHECK(Eigen::AngleAxisd(s.T_world_base.linear() * T_true.linear().transpose()).angle() < 1e-6);
}

/// The 320 × 240 piston with its base free, rendered at frame `f` of the
/// truth: colour with noise, and depth (exact Z of the model, 0 elsewhere).
struct RenderedFrame {
  std::vector<cv::Mat> images, depth;
};

RenderedFrame render_frame(const Scenario& sc, const State& truth) {
  render::Renderer renderer(sc.cameras[0].camera.width, sc.cameras[0].camera.height);
  renderer.set_links(render::link_models(sc.mechanism, sc.link_meshes));
  ChainData data = make_chain_data(sc.mechanism);
  forward_kinematics(sc.mechanism, truth, data);
  render::RenderRequest req = test::colour_request();
  req.depth = true;
  RenderedFrame out;
  for (const CameraSpec& c : sc.cameras) {
    render::RenderOutput r = renderer.render(c.camera, data.T_world_link, req);
    out.images.push_back(r.color);
    out.depth.push_back(r.depth);
  }
  return out;
}

double base_error_mm(const State& a, const State& b) {
  return 1e3 * (a.T_world_base.translation() - b.T_world_base.translation()).norm();
}

TEST_CASE("the tracker with depth pulls a free base 6 mm off along the view back onto the truth",
          "[tracker][depth]") {
  Scenario sc = test::piston_scenario(320, 240);
  const State truth = ground_truth_state(sc, 0);
  const RenderedFrame frame = render_frame(sc, truth);
  // 6 mm along camera 0's optical axis: the direction stereo silhouettes
  // resolve worst.
  const Vec3 axis = sc.cameras[0].camera.T_cam_world.linear().row(2).transpose();
  State start = truth;
  start.T_world_base.translation() += 0.006 * axis;

  TrackerOptions opt = sc.tracker;
  opt.solver.fix_base = false;
  opt.init_search = InitSearch::kOff;
  opt.depth.stride_px = 2;  // the piston's rods are a few pixels wide at 320 x 240
  std::vector<PinholeCamera> cams;
  for (const CameraSpec& c : sc.cameras) cams.push_back(c.camera);

  SECTION("depth alone") {
    opt.modalities = {"depth"};
    Tracker tracker(sc.mechanism, sc.link_meshes, cams, opt, start);
    const TrackResult r = tracker.track(frame.images, frame.depth);
    const auto* depth = dynamic_cast<const DepthModality*>(tracker.modality("depth"));
    REQUIRE(depth);
    CHECK(depth->pairs(0).size() > 200);
    // Along the view depth fixes the base; across it the faces seen
    // face-on do not, and the point rows only keep the base from running
    // off (17 m without them): it stays within a fraction of a millimetre
    // of where it started, there the truth.
    const Vec3 e = r.state.T_world_base.translation() - truth.T_world_base.translation();
    const double along_mm = 1e3 * axis.dot(e), across_mm = 1e3 * (e - axis.dot(e) * axis).norm();
    INFO("along the view " << along_mm << " mm, across " << across_mm << " mm");
    CHECK(std::abs(along_mm) < 0.05);
    CHECK(across_mm < 1.0);
  }
  SECTION("with the silhouettes, and without depth for comparison") {
    opt.modalities = {"silhouette", "depth"};
    Tracker with(sc.mechanism, sc.link_meshes, cams, opt, start);
    const double e_with = base_error_mm(with.track(frame.images, frame.depth).state, truth);
    Tracker without(sc.mechanism, sc.link_meshes, cams, opt, start);
    const double e_without = base_error_mm(without.track(frame.images).state, truth);
    INFO("base error with depth " << e_with << " mm, silhouettes alone " << e_without << " mm");
    CHECK(e_with < 0.3);
    CHECK(e_with < 0.5 * e_without);
  }
}

TEST_CASE("depth pairs from the rendered depth match those from the points buffer: points to microns, normals to a degree",
          "[tracker][depth]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const State truth = ground_truth_state(sc, 0);
  const RenderedFrame frame = render_frame(sc, truth);
  test::ModelAt model(sc, truth);
  const std::vector<PinholeCamera>& cams = model.cams;
  render::RenderRequest geo = test::geometry_request(cv::Rect(20, 10, 280, 220));
  const render::RenderOutput with_points = model.render(0, geo);
  geo.points = false;
  const render::RenderOutput depth_only = model.render(0, geo);
  REQUIRE(depth_only.points.empty());

  TrackerOptions opt = sc.tracker;
  opt.depth.stride_px = 2;
  const ModalityContext ctx{&sc.mechanism, &cams, &opt};
  const auto pairs_of = [&](const render::RenderOutput& r) {
    DepthModality depth(ctx);
    const CameraView view = model.view(0, frame.images[0], r, &frame.depth[0]);
    depth.begin_round();
    REQUIRE(depth.prepare(view));
    return depth.pairs(0);
  };
  const std::vector<DepthPair> a = pairs_of(with_points), b = pairs_of(depth_only);
  REQUIRE(a.size() > 200);
  // The same pixels qualify but for a few at a normal's agreement test.
  CHECK(std::abs(static_cast<double>(a.size()) - static_cast<double>(b.size())) <= 0.02 * a.size());
  // Both walk the same grid in the same order: a pixel's pair has the same
  // measured point in both lists, a few places apart at most.
  std::size_t j = 0, matched = 0;
  for (const DepthPair& p : a) {
    for (std::size_t k = j; k < std::min(b.size(), j + 8); ++k) {
      if ((b[k].q_world - p.q_world).norm() > 1e-9) continue;
      ++matched;
      CHECK(b[k].link == p.link);
      CHECK((b[k].p_link - p.p_link).norm() < 1e-5);  // float depth against float points: microns
      CHECK(b[k].n_link.dot(p.n_link) > std::cos(1.0 * M_PI / 180.0));
      j = k + 1;
      break;
    }
  }
  CHECK(matched >= 0.97 * a.size());
}

TEST_CASE("depth in front of the model is an occluder, not a residual", "[tracker][depth]") {
  Scenario sc = test::piston_scenario(320, 240);
  const State truth = ground_truth_state(sc, 0);
  RenderedFrame frame = render_frame(sc, truth);
  // A slab 5 cm in front of the model over the left half of every camera's image.
  for (cv::Mat& d : frame.depth) {
    cv::Mat left = d(cv::Rect(0, 0, d.cols / 2, d.rows));
    cv::Mat m = left > 0.0f;
    cv::Mat nearer = left - 0.05f;
    nearer.copyTo(left, m);
  }
  TrackerOptions opt = sc.tracker;
  opt.modalities = {"depth"};
  opt.solver.fix_base = false;
  opt.init_search = InitSearch::kOff;
  opt.depth.stride_px = 2;
  std::vector<PinholeCamera> cams;
  for (const CameraSpec& c : sc.cameras) cams.push_back(c.camera);
  Tracker tracker(sc.mechanism, sc.link_meshes, cams, opt, truth);
  const TrackResult r = tracker.track(frame.images, frame.depth);
  const auto* depth = dynamic_cast<const DepthModality*>(tracker.modality("depth"));
  REQUIRE(depth);
  CHECK(depth->occluded(0) > 20);
  CHECK(depth->pairs(0).size() > 100);
  for (const DepthPair& p : depth->pairs(0)) {
    const Vec3 q_cam = cams[0].to_camera(p.q_world);
    CHECK(cams[0].project_camera(q_cam).x() >= 160.0 - 1.0);  // none from the slab
  }
  CHECK(base_error_mm(r.state, truth) < 0.05);
}

TEST_CASE("the depth silhouette's contour rows move the model across the view, where the depth rows do not",
          "[tracker][depth]") {
  // The pantograph stands free (the piston's links sit in its housing, a
  // static occluder at their depth, which the depth silhouette cannot tell
  // from them; it leaves them as the model has them).
  Scenario sc = load_scenario(std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios/pantograph/scenario.json",
                              "pantograph-free");
  for (CameraSpec& c : sc.cameras) {
    // Half the size: pixel centres at integers, (u + 0.5) scales.
    c.camera.K.topRows<2>() *= 0.5;
    c.camera.K(0, 2) -= 0.25;
    c.camera.K(1, 2) -= 0.25;
    c.camera.width /= 2;
    c.camera.height /= 2;
  }
  const State truth = ground_truth_state(sc, 0);
  RenderedFrame frame = render_frame(sc, truth);
  for (cv::Mat& d : frame.depth) {
    // What a structured-light sensor does at the model's outline: no depth
    // one pixel on either side of the edge (the silhouette splits the band).
    const cv::Mat fg = d > 0.0f;
    cv::Mat inner, outer;
    cv::erode(fg, inner, cv::Mat());
    cv::dilate(fg, outer, cv::Mat());
    d.setTo(0.0f, outer & ~inner);
  }
  TrackerOptions opt = sc.tracker;
  opt.modalities = {"depth"};
  opt.depth.stride_px = 2;
  opt.solver.fix_base = false;
  opt.init_search = InitSearch::kOff;
  std::vector<PinholeCamera> cams;
  for (const CameraSpec& c : sc.cameras) cams.push_back(c.camera);
  // 4 mm (about 2.5 px) off across camera 0's view.
  State start = truth;
  start.T_world_base.translation() += 0.004 * sc.cameras[0].camera.T_cam_world.linear().row(0).transpose();
  const auto base_error_after = [&](bool contours) {
    TrackerOptions o = opt;
    o.depth.contours = contours;
    Tracker tracker(sc.mechanism, sc.link_meshes, cams, o, start);
    const TrackResult r = tracker.track(frame.images, frame.depth);
    const auto* depth = dynamic_cast<const DepthModality*>(tracker.modality("depth"));
    REQUIRE(depth);
    if (contours) {
      CHECK(depth->contours(0).size() > 30);
      CHECK(depth->silhouette(0).size() == depth->silhouette_roi(0).size());

    } else {
      CHECK(depth->contours(0).empty());
    }
    return base_error_mm(r.state, truth);
  };
  const double with = base_error_after(true), without = base_error_after(false);
  INFO("base error with the depth silhouette " << with << " mm, depth rows alone " << without << " mm (from 4 mm)");
  CHECK(with < 1.0);
  CHECK(without > 3.0);
}

}  // namespace
}  // namespace lct
