#include "synth/scene.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "core/stopwatch.hpp"
#include "render/link_models.hpp"
#include "scenarios/mesh_primitives.hpp"
#include "synth/depth_sensor.hpp"

namespace lct::synth {
namespace {

using Clock = std::chrono::steady_clock;

bool has_distortion(const std::vector<double>& D) {
  return std::any_of(D.begin(), D.end(), [](double d) { return d != 0.0; });
}

SE3 pose_from(const Mat3& R, const Vec3& t) {
  SE3 T = SE3::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

/// A rotation whose z axis is `z` (unit) and whose x axis is as close to `x_hint` as possible.
Mat3 frame_with_z(const Vec3& z, const Vec3& x_hint) {
  Vec3 x = (x_hint - x_hint.dot(z) * z);
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  Mat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

/// A rectangle in the z = 0 plane centred at the origin, facing +z, with
/// texture coordinates (0,0) at (-w/2, -h/2) and (1,1) at (w/2, h/2).
TriMesh make_textured_plane(float width, float height) {
  TriMesh m;
  const float w = width * 0.5f, h = height * 0.5f;
  m.positions = {{-w, -h, 0}, {w, -h, 0}, {w, h, 0}, {-w, h, 0}};
  m.normals.assign(4, Eigen::Vector3f::UnitZ());
  m.indices = {0, 1, 2, 0, 2, 3};
  m.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return m;
}

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = a * 0x9E3779B97F4A7C15ULL ^ (b + 0x7F4A7C159E3779B9ULL + (a << 6) + (a >> 2));
  h ^= h >> 31;
  return h * 0xBF58476D1CE4E5B9ULL;
}

/// Mixed into a frame's and camera's seed for the depth noise, so that it
/// draws other numbers than the colour noise of the same frame and camera.
constexpr std::uint64_t kDepthNoiseStream = 0xDE7A;

}  // namespace

SceneRenderer::SceneRenderer(const Scenario& scenario) : scenario_(scenario) {
  if (scenario.cameras.empty()) throw InputError(scenario.source.string() + ": cameras: expected at least one camera");
  if (scenario.mechanism.num_links() > 254) {
    throw InputError(scenario.source.string() + ": links: at most 254 links fit 8-bit masks");
  }
  int max_w = 0, max_h = 0;
  for (const CameraSpec& c : scenario.cameras) {
    max_w = std::max(max_w, c.camera.width);
    max_h = std::max(max_h, c.camera.height);
  }
  renderer_ = std::make_unique<render::Renderer>(max_w, max_h);

  const std::vector<render::LinkModel> links = render::link_models(scenario.mechanism, scenario.link_meshes, scenario.link_textures);

  for (const CameraSpec& c : scenario.cameras) {
    distortion_.push_back(has_distortion(c.distortion)
                              ? make_distortion_maps(c.camera.K, c.distortion, cv::Size(c.camera.width, c.camera.height))
                              : DistortionMaps{});
  }

  // The dressing is laid out around the object as camera 0 sees it at frame 0.
  const PinholeCamera& cam0 = scenario.cameras[0].camera;
  object_center_world_ = scenario.motion.base_pose(0).translation();
  const SE3 T_world_cam0 = cam0.T_cam_world.inverse();
  view_dir_world_ = T_world_cam0.linear().col(2);
  right_world_ = T_world_cam0.linear().col(0);
  down_world_ = T_world_cam0.linear().col(1);
  object_distance_ = std::max(0.05, (object_center_world_ - cam0.center_world()).dot(view_dir_world_));

  build_background();  // before the links: it renders the plane alone
  renderer_->set_links(links);
  build_distractors();
  build_occluder();
}

SceneRenderer::~SceneRenderer() = default;

void SceneRenderer::build_background() {
  const SceneSpec& scene = scenario_.scene;
  // A plane facing camera 0, 0.6 object distances behind the object, large
  // enough to fill every camera's view at that depth.
  const double depth = object_distance_ * 1.6;
  const Vec3 centre = scenario_.cameras[0].camera.center_world() + depth * view_dir_world_;
  background_plane_ = {view_dir_world_, centre};
  double half_w = 0.0, half_h = 0.0;
  for (const CameraSpec& c : scenario_.cameras) {
    const Vec3 o = c.camera.center_world();
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(c.camera.width, 0),
                                     Eigen::Vector2d(0, c.camera.height),
                                     Eigen::Vector2d(c.camera.width, c.camera.height)}) {
      const Vec3 d = c.camera.direction_world(px);
      const double s = (centre - o).dot(view_dir_world_) / d.dot(view_dir_world_);
      const Vec3 hit = o + s * d - centre;
      half_w = std::max(half_w, std::abs(hit.dot(right_world_)));
      half_h = std::max(half_h, std::abs(hit.dot(down_world_)));
    }
  }
  const float w = static_cast<float>(2.4 * half_w), h = static_cast<float>(2.4 * half_h);
  TriMesh plane = make_textured_plane(w, h);
  // Plane frame: x right, y down (so texture rows run down the image), z towards camera 0.
  Mat3 R;
  R.col(0) = right_world_;
  R.col(1) = down_world_;
  R.col(2) = right_world_.cross(down_world_);
  cv::Mat texture;
  const int tex_w = 1024;
  const int tex_h = std::max(16, static_cast<int>(tex_w * h / w));
  texture = scene.background == Background::kClutter ? make_clutter(cv::Size(tex_w, tex_h), scene.seed)
                                                           : make_plain(cv::Size(tex_w, tex_h), scene.seed);
  if (scene.background == Background::kPlain) {
    // Tint the plain texture with the scenario's background colour (linear → 8-bit sRGB-ish scale).
    const Eigen::Vector3f c = scene.background_color;
    std::vector<cv::Mat> ch;
    cv::split(texture, ch);
    const float rgb[3] = {c.z(), c.y(), c.x()};  // BGR order
    for (int i = 0; i < 3; ++i) ch[i].convertTo(ch[i], CV_8U, std::pow(std::clamp(rgb[i], 0.0f, 1.0f), 1.0f / 2.2f) / 0.65);
    cv::merge(ch, texture);
  }
  plane.base_color = Eigen::Vector3f::Ones();  // the texture's colours as they are
  // The plane never moves: render it once per camera, alone (the renderer has
  // no links or other static meshes yet), and composite it where nothing else
  // is drawn, instead of shading every background pixel again in every frame.
  renderer_->add_static_mesh(plane, pose_from(R, centre), kBackgroundLabel, texture);
  render::RenderRequest request;
  request.ids = false;
  request.lighting = base_lighting();
  for (const CameraSpec& c : scenario_.cameras) {
    request.depth = c.depth.enabled;
    request.normals = c.depth.enabled && depth_needs_normals(c.depth);
    render::RenderOutput r = renderer_->render(c.camera, {}, request);
    background_.push_back(r.color);
    background_depth_.push_back(r.depth);
    background_normals_.push_back(r.normals);
  }
  renderer_->clear_static_meshes();
}

render::Lighting SceneRenderer::base_lighting() const {
  const SceneSpec& scene = scenario_.scene;
  const LightSpec light = scene.lights.empty() ? LightSpec{} : scene.lights.front();
  render::Lighting lighting;
  lighting.direction_world = light.direction_world;
  lighting.intensity = light.intensity;
  lighting.ambient = scene.ambient;
  return lighting;
}

void SceneRenderer::build_distractors() {
  const SceneSpec& scene = scenario_.scene;
  cv::RNG rng(mix(scene.seed, 101));
  const double depth = object_distance_ * 1.3;  // between the object and the background
  const Vec3 plane_centre = scenario_.cameras[0].camera.center_world() + depth * view_dir_world_;
  const double scale = object_distance_ * 0.35;  // arm sizes relative to the view
  for (int i = 0; i < scene.distractors; ++i) {
    Arm arm;
    const double side = rng.uniform(0, 2) ? 1.0 : -1.0;
    arm.shoulder_world = plane_centre + side * scale * rng.uniform(1.3, 1.7) * right_world_ +
                         scale * rng.uniform(-0.6, 0.8) * down_world_;
    arm.rest_direction_world = (-side * right_world_ + rng.uniform(-0.4, 0.4) * down_world_).normalized();
    arm.swing_axis_world = right_world_.cross(down_world_);
    arm.upper_len = scale * rng.uniform(0.7, 0.9);
    arm.lower_len = scale * rng.uniform(0.6, 0.8);
    arm.phase = rng.uniform(0.0, 2.0 * std::numbers::pi);
    arm.speed = rng.uniform(0.03, 0.07);
    const bool skin = rng.uniform(0, 2) == 0;
    const Eigen::Vector3f color = skin ? Eigen::Vector3f(0.8f, 0.55f, 0.4f)
                                       : Eigen::Vector3f(rng.uniform(0.1f, 0.9f), rng.uniform(0.1f, 0.9f), rng.uniform(0.1f, 0.9f));
    const double thick = scale * 0.18;
    // Boxes along +x from the origin (the joint end).
    TriMesh upper, lower;
    upper.base_color = lower.base_color = color;
    meshgen::add_box(upper, Vec3(arm.upper_len * 0.5, 0, 0), Vec3(arm.upper_len, thick, thick));
    meshgen::add_box(lower, Vec3(arm.lower_len * 0.5, 0, 0), Vec3(arm.lower_len, thick * 0.85, thick * 0.85));
    arm.upper = renderer_->add_static_mesh(upper, SE3::Identity(), kDistractorLabel + 2 * i);
    arm.lower = renderer_->add_static_mesh(lower, SE3::Identity(), kDistractorLabel + 2 * i + 1);
    arms_.push_back(arm);
  }
}

void SceneRenderer::build_occluder() {
  const OccluderSpec& occ = scenario_.scene.occluder;
  if (!occ.enabled) return;
  const double s = object_distance_ * 0.06;  // palm width, at 0.55 object distances
  TriMesh hand;
  constexpr int kSegments = 16;
  if (occ.kind == "box") {
    meshgen::add_box(hand, Vec3::Zero(), Vec3(1.2 * s, 1.6 * s, 0.3 * s));
  } else {
    // Palm, four fingers and a thumb, fingers pointing up (−y, image up), and
    // a forearm reaching down out of the image.
    meshgen::add_box(hand, Vec3::Zero(), Vec3(s, 1.1 * s, 0.3 * s));
    for (int f = 0; f < 4; ++f) {
      const Vec3 base((-0.375 + 0.25 * f) * s, -0.5 * s, 0.0);
      const double len = s * (f == 0 || f == 3 ? 0.75 : 0.95);
      meshgen::add_cylinder(hand, base, base - Vec3(0, len, 0), 0.1 * s, kSegments);
    }
    const Vec3 thumb_base(-0.5 * s, 0.1 * s, 0.0);
    const Vec3 thumb_dir(-std::sqrt(0.5), std::sqrt(0.5), 0.0);
    meshgen::add_cylinder(hand, thumb_base, thumb_base + 0.7 * s * thumb_dir, 0.12 * s, kSegments);
    meshgen::add_box(hand, Vec3(0, 2.0 * s, 0), Vec3(0.8 * s, 3.0 * s, 0.35 * s));
  }
  hand.base_color = Eigen::Vector3f(0.78f, 0.52f, 0.38f);  // skin
  occluder_ = renderer_->add_static_mesh(hand, SE3::Identity(), kOccluderLabel);
  renderer_->set_static_mesh_visible(occluder_, false);
}

void SceneRenderer::pose_dressing(int frame) {
  for (const Arm& arm : arms_) {
    const double t = arm.phase + arm.speed * frame;
    const double a1 = 0.6 * std::sin(t);
    const double a2 = 0.5 + 0.7 * std::sin(1.6 * t + 0.8);
    const Mat3 R1 = Eigen::AngleAxisd(a1, arm.swing_axis_world).toRotationMatrix() *
                    frame_with_z(arm.swing_axis_world, arm.rest_direction_world);
    const Vec3 elbow = arm.shoulder_world + arm.upper_len * R1.col(0);
    const Mat3 R2 = Eigen::AngleAxisd(a2, arm.swing_axis_world).toRotationMatrix() * R1;
    renderer_->set_static_mesh_pose(arm.upper, pose_from(R1, arm.shoulder_world));
    renderer_->set_static_mesh_pose(arm.lower, pose_from(R2, elbow));
  }
  if (occluder_ >= 0) {
    const OccluderSpec& occ = scenario_.scene.occluder;
    const int last = occ.end_frame < 0 ? scenario_.motion.frames - 1 : occ.end_frame;
    const bool visible = frame >= occ.start_frame && frame <= last;
    renderer_->set_static_mesh_visible(occluder_, visible);
    if (visible) {
      // Halfway between camera 0 and the object, sweeping left-right across it.
      const double span = std::max(1, last - occ.start_frame);
      const double s = (frame - occ.start_frame) / span;
      const double sweep = std::sin(2.0 * std::numbers::pi * s * 1.5);
      const double dist = object_distance_ * 0.55;
      const Vec3 c = scenario_.cameras[0].camera.center_world() + dist * view_dir_world_ +
                     sweep * object_distance_ * 0.08 * right_world_ + object_distance_ * 0.03 * down_world_;
      Mat3 R;
      R.col(0) = right_world_;
      R.col(1) = down_world_;
      R.col(2) = right_world_.cross(down_world_);
      const Mat3 tilt = Eigen::AngleAxisd(0.3 * sweep, R.col(2)).toRotationMatrix();
      renderer_->set_static_mesh_pose(occluder_, pose_from(tilt * R, c));
    }
  }
}

std::vector<CameraImages> SceneRenderer::render(int frame, const std::vector<SE3>& T_world_link) {
  const SceneSpec& scene = scenario_.scene;
  pose_dressing(frame);
  render::RenderRequest request;
  request.color = true;
  request.ids = true;
  request.tracked_ids_only = false;
  // Lighting: the scenario's first light with a slow deterministic flicker of ±8 %.
  const double flicker = 1.0 + 0.08 * std::sin(0.05 * frame + static_cast<double>(scene.seed % 97));
  request.lighting = base_lighting();
  request.lighting.intensity *= flicker;

  std::vector<CameraImages> out;
  const int num_links = scenario_.mechanism.num_links();
  for (std::size_t c = 0; c < scenario_.cameras.size(); ++c) {
    const CameraSpec& camera = scenario_.cameras[c];
    // The seed of this frame's and camera's noise (the depth noise mixes in a stream of its own).
    const std::uint64_t camera_seed = mix(mix(scene.seed, static_cast<std::uint64_t>(frame)), c);
    // Depth and normals only for a camera with depth: nothing more to draw otherwise.
    request.depth = camera.depth.enabled;
    request.normals = camera.depth.enabled && depth_needs_normals(camera.depth);
    auto t0 = Clock::now();
    // Into buffers kept from the last camera: ids, depth and normals are used
    // up below; the colour image leaves with `img`, so it is always new.
    render::RenderOutput& r = buffers_;
    r.color.release();
    renderer_->render(camera.camera, T_world_link, request, r);
    render_seconds_ += seconds_since(t0);
    t0 = Clock::now();
    CameraImages img;
    const cv::Mat& ids = r.ids;
    // The background plane where nothing nearer is drawn, under the same flicker.
    background_[c].convertTo(background_scaled_, CV_8UC3, flicker);
    cv::compare(ids, 0, nothing_drawn_, cv::CMP_EQ);
    background_scaled_.copyTo(r.color, nothing_drawn_);
    // Labels of the links only: dressing becomes 0.
    img.mask = cv::Mat(ids.size(), CV_8UC1);
    for (int y = 0; y < ids.rows; ++y) {
      const auto* src = ids.ptr<std::uint16_t>(y);
      auto* dst = img.mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < ids.cols; ++x) dst[x] = src[x] <= num_links ? static_cast<std::uint8_t>(src[x]) : 0;
    }
    img.color = r.color;
    if (scene.blur_sigma_px > 0.0) cv::GaussianBlur(img.color, img.color, cv::Size(0, 0), scene.blur_sigma_px);
    if (camera.depth.enabled) {
      // The plane's depth and normals where nothing nearer is drawn, as its colour.
      background_depth_[c].copyTo(r.depth, nothing_drawn_);
      if (request.normals) background_normals_[c].copyTo(r.normals, nothing_drawn_);
      img.depth = simulate_depth(r.depth, r.normals, camera.camera.K, camera.depth, mix(camera_seed, kDepthNoiseStream));
    }
    if (!distortion_[c].map_x.empty()) {
      img.color = apply_distortion(img.color, distortion_[c]);
      img.mask = apply_distortion(img.mask, distortion_[c]);
      if (!img.depth.empty()) img.depth = apply_distortion_to_depth(img.depth, distortion_[c]);
    }
    add_gaussian_noise(img.color, scene.noise_sigma, camera_seed);
    dressing_seconds_ += seconds_since(t0);
    out.push_back(std::move(img));
  }
  return out;
}

}  // namespace lct::synth
