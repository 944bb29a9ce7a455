#include "synth/bop_export.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/stopwatch.hpp"
#include "render/link_models.hpp"
#include "render/renderer.hpp"
#include "scenarios/bop_io.hpp"
#include "scenarios/frame_io.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/scan_formats.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/sequence_layout.hpp"
#include "scenarios/sequence_manifest.hpp"
#include "scenarios/state_io.hpp"
#include "synth/png_writer.hpp"
#include "synth/scene.hpp"

namespace lct::synth {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kMmPerM = 1000.0;


/// Linear [0, 1] to 8-bit sRGB.
std::uint8_t srgb_encode(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);
  const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
  return static_cast<std::uint8_t>(std::lround(255.0 * s));
}

double srgb_decode(std::uint8_t v) {
  const double s = v / 255.0;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

/// An object's model: the link's mesh in mm with its origin at its bounding
/// box's centre, its vertex colours and its encoded PLY.
struct ObjectModel {
  int link = -1;
  Vec3 center_link_m = Vec3::Zero();  ///< model origin in the link frame
  std::string ply;
  bop::ModelInfo info;
  int obj_id = -1;
};

/// The largest distance between two of `points` (exact: a pair (i, j) is
/// skipped only when r_i + r_j, its bound through the centroid, cannot beat
/// the best so far).
double diameter(std::vector<Vec3> points) {
  if (points.size() < 2) return 0.0;
  Vec3 g = Vec3::Zero();
  for (const Vec3& p : points) g += p;
  g /= static_cast<double>(points.size());
  std::vector<std::pair<double, Vec3>> by_r;
  by_r.reserve(points.size());
  for (const Vec3& p : points) by_r.emplace_back((p - g).norm(), p);
  std::sort(by_r.begin(), by_r.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  double best = 0.0;
  for (std::size_t i = 0; i < by_r.size(); ++i) {
    if (2.0 * by_r[i].first <= best) break;
    for (std::size_t j = i + 1; j < by_r.size(); ++j) {
      if (by_r[i].first + by_r[j].first <= best) break;
      best = std::max(best, (by_r[i].second - by_r[j].second).norm());
    }
  }
  return best;
}

ObjectModel make_object_model(const Scenario& sc, int k) {
  TriMesh mesh = sc.link_meshes[static_cast<std::size_t>(k)];
  if (mesh.normals.empty()) compute_vertex_normals(mesh);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : mesh.positions) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  ObjectModel m;
  m.link = k;
  m.center_link_m = 0.5 * (lo + hi);
  for (auto& p : mesh.positions) p = ((p.cast<double>() - m.center_link_m) * kMmPerM).cast<float>();

  const cv::Mat texture = static_cast<std::size_t>(k) < sc.link_textures.size()
                              ? sc.link_textures[static_cast<std::size_t>(k)]
                              : cv::Mat();
  const bool textured = !texture.empty() && mesh.texcoords.size() == mesh.positions.size();
  std::vector<VertexColor> colors(mesh.positions.size());
  for (std::size_t i = 0; i < colors.size(); ++i) {
    Eigen::Vector3d c = mesh.base_color.cast<double>();
    if (textured) {
      // The texture at the vertex (nearest texel, repeating as the renderer does).
      const Eigen::Vector2f& t = mesh.texcoords[i];
      const double u = t.x() - std::floor(t.x()), v = t.y() - std::floor(t.y());
      const int x = std::min(texture.cols - 1, static_cast<int>(u * texture.cols));
      const int y = std::min(texture.rows - 1, static_cast<int>(v * texture.rows));
      const cv::Vec3b bgr = texture.at<cv::Vec3b>(y, x);
      c = c.cwiseProduct(Eigen::Vector3d(srgb_decode(bgr[2]), srgb_decode(bgr[1]), srgb_decode(bgr[0])));
    }
    colors[i] = {srgb_encode(c.x()), srgb_encode(c.y()), srgb_encode(c.z())};
  }
  mesh.texcoords.clear();
  const std::string& link_name = sc.mechanism.links[static_cast<std::size_t>(k)].name;
  m.ply = encode_mesh_ply(mesh, "link '" + link_name + "' as a BOP model", colors);

  std::vector<Vec3> points;
  points.reserve(mesh.positions.size());
  for (const auto& p : mesh.positions) points.push_back(p.cast<double>());
  std::sort(points.begin(), points.end(), [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  Vec3 pmin = points.front(), pmax = points.front();
  for (const Vec3& p : points) {
    pmin = pmin.cwiseMin(p);
    pmax = pmax.cwiseMax(p);
  }
  m.info.min = pmin;
  m.info.size = pmax - pmin;
  m.info.diameter = diameter(std::move(points));
  return m;
}

/// The pixels (x0, y0, x1, y1 exclusive, image coordinates, possibly beyond
/// the image) a mesh can cover: its vertices' projections with a pixel of
/// margin. nullopt when a vertex is not in front of the camera (its image is
/// then unbounded).
std::optional<cv::Rect> projected_bounds(const TriMesh& mesh, const SE3& T_cam_link, const Mat3& K) {
  double umin = std::numeric_limits<double>::infinity(), vmin = umin, umax = -umin, vmax = -umin;
  for (const auto& pf : mesh.positions) {
    const Vec3 p = T_cam_link * pf.cast<double>();
    if (!(p.z() > 1e-6)) return std::nullopt;
    const double x = p.x() / p.z(), y = p.y() / p.z();
    const double u = K(0, 0) * x + K(0, 1) * y + K(0, 2), v = K(1, 1) * y + K(1, 2);
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
  }
  constexpr double kLimit = 1e8;
  if (!(umax < kLimit && vmax < kLimit && umin > -kLimit && vmin > -kLimit)) return std::nullopt;
  const int x0 = static_cast<int>(std::floor(umin)) - 1, y0 = static_cast<int>(std::floor(vmin)) - 1;
  const int x1 = static_cast<int>(std::ceil(umax)) + 2, y1 = static_cast<int>(std::ceil(vmax)) + 2;
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

/// Pixel bounds accumulated as the BOP toolkit's calc_2d_bbox does.
struct Bounds {
  int xmin = std::numeric_limits<int>::max(), ymin = std::numeric_limits<int>::max();
  int xmax = std::numeric_limits<int>::min(), ymax = std::numeric_limits<int>::min();
  void add(int x, int y) {
    xmin = std::min(xmin, x);
    ymin = std::min(ymin, y);
    xmax = std::max(xmax, x);
    ymax = std::max(ymax, y);
  }
  std::array<int, 4> box() const { return {xmin, ymin, xmax - xmin, ymax - ymin}; }
};

/// Counts and bounds the pixels of `ids` equal to `id`, offset by (dx, dy).
std::int64_t count_id(const cv::Mat& ids, unsigned id, int dx, int dy, Bounds& bounds) {
  std::int64_t n = 0;
  for (int y = 0; y < ids.rows; ++y) {
    const auto* row = ids.ptr<std::uint16_t>(y);
    for (int x = 0; x < ids.cols; ++x) {
      if (row[x] != id) continue;
      ++n;
      bounds.add(x + dx, y + dy);
    }
  }
  return n;
}

/// The silhouette of link k drawn alone, as the BOP toolkit's calc_gt_info
/// renders it: `mask` (CV_8UC1 0/255) inside the image, and the count and
/// bounds of every pixel of the 3W x 3H canvas around it (truncated parts
/// included), rendered in tiles of the image's size.
struct Silhouette {
  cv::Mat mask;
  std::int64_t px_count_all = 0;
  Bounds bounds;
};

Silhouette render_alone(render::Renderer& renderer, render::RenderOutput& out, const PinholeCamera& camera,
                        const std::vector<SE3>& T_world_link, int k, const TriMesh& mesh) {
  const int W = camera.width, H = camera.height;
  Silhouette s;
  s.mask = cv::Mat::zeros(H, W, CV_8UC1);
  const cv::Rect canvas(-W, -H, 3 * W, 3 * H);
  const std::optional<cv::Rect> b =
      projected_bounds(mesh, camera.T_cam_world * T_world_link[static_cast<std::size_t>(k)], camera.K);
  const cv::Rect reach = b ? (*b & canvas) : canvas;
  render::RenderRequest request;
  request.color = false;
  request.depth = false;
  request.ids = true;
  request.only_link = k;
  const unsigned id = static_cast<unsigned>(k + 1);
  for (int ty = -1; ty <= 1; ++ty) {
    for (int tx = -1; tx <= 1; ++tx) {
      const cv::Rect tile(tx * W, ty * H, W, H);
      const cv::Rect part = reach & tile;
      if (part.empty()) continue;
      PinholeCamera shifted = camera;
      shifted.K(0, 2) -= tx * W;
      shifted.K(1, 2) -= ty * H;
      // The image itself is rendered whole, as synth rendered its labels: a
      // region of interest shifts the viewport, and the rasteriser may then
      // decide a pixel centre on an edge the other way (1 pixel in 60
      // 640x480 stereo frames of the piston did).
      const bool image = tx == 0 && ty == 0;
      request.roi = image ? cv::Rect() : cv::Rect(part.x - tile.x, part.y - tile.y, part.width, part.height);
      const cv::Rect covered = image ? tile : part;
      renderer.render(shifted, T_world_link, request, out);
      s.px_count_all += count_id(out.ids, id, covered.x, covered.y, s.bounds);
      if (image) s.mask.setTo(255, out.ids == id);
    }
  }
  return s;
}

/// Holds an exclusive flock on DATASET/.lctrack-bop.lock while alive.
class DatasetLock {
 public:
  explicit DatasetLock(const fs::path& dataset) {
    const fs::path file = dataset / ".lctrack-bop.lock";
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(file.string() + ": cannot open the lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX) != 0) {
      const int err = errno;
      ::close(fd_);
      throw std::runtime_error(file.string() + ": cannot lock: " + std::strerror(err));
    }
  }
  ~DatasetLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  DatasetLock(const DatasetLock&) = delete;
  DatasetLock& operator=(const DatasetLock&) = delete;

 private:
  int fd_ = -1;
};

/// Gives every object its id (the registry's for a link it knows, the next
/// free one otherwise) and writes the new models, models_info.json, the
/// registry and, once, camera.json. Returns the number of new objects.
int register_objects(const fs::path& dataset, const std::string& mechanism_name, const Scenario& sc,
                     std::vector<ObjectModel>& objects) {
  const fs::path models = dataset / bop::keys::kModelsDir;
  fs::create_directories(dataset);
  DatasetLock lock(dataset);
  const fs::path registry_file = dataset / bop::keys::kObjectRegistry;
  std::vector<bop::ObjectRecord> registry = bop::read_object_registry(registry_file);
  std::map<int, bop::ModelInfo> info = bop::read_models_info(models / bop::keys::kModelsInfo);
  fs::create_directories(models);
  int next_id = 1;
  for (const auto& r : registry) next_id = std::max(next_id, r.obj_id + 1);
  for (const auto& [id, m] : info) next_id = std::max(next_id, id + 1);
  // Every object is checked against the registry before anything is
  // written: a refused link leaves no new model behind.
  std::vector<const ObjectModel*> added;
  for (ObjectModel& m : objects) {
    const std::string& link = sc.mechanism.links[static_cast<std::size_t>(m.link)].name;
    const std::string digest = bop::fnv1a64_hex(m.ply);
    auto it = std::find_if(registry.begin(), registry.end(),
                           [&](const bop::ObjectRecord& r) { return r.mechanism == mechanism_name && r.link == link; });
    if (it != registry.end()) {
      if (it->ply_fnv1a64 != digest || it->ply_bytes != m.ply.size()) {
        throw InputError(registry_file.string() + ": object " + std::to_string(it->obj_id) + " is link '" + link +
                         "' of mechanism '" + mechanism_name + "' with another model (" +
                         bop::model_file_name(it->obj_id) + ", " + std::to_string(it->ply_bytes) +
                         " bytes); this sequence's link has another mesh, colour or size (expected the same "
                         "model: export into another dataset, or rename the mechanism)");
      }
      m.obj_id = it->obj_id;
      continue;
    }
    if (next_id > 999999) throw InputError(registry_file.string() + ": no object id left (at most 999999 objects)");
    m.obj_id = next_id++;
    info[m.obj_id] = m.info;
    registry.push_back({m.obj_id, mechanism_name, link, m.ply.size(), digest});
    added.push_back(&m);
  }
  for (const ObjectModel* m : added) {
    write_bytes_atomic(models / bop::model_file_name(m->obj_id), m->ply.data(), m->ply.size());
  }
  if (!added.empty()) {
    bop::write_models_info(models / bop::keys::kModelsInfo, info);
    bop::write_object_registry(registry_file, registry);
  }
  const fs::path camera_json = dataset / bop::keys::kCameraJson;
  if (!fs::exists(camera_json)) {
    const CameraSpec& c0 = sc.cameras.front();
    bop::write_camera_json(camera_json, c0.camera, c0.depth.enabled ? c0.depth.scale_mm : DepthSpec{}.scale_mm);
  }
  return static_cast<int>(added.size());
}

void check_split(const std::string& split) {
  bool ok = !split.empty() && split.size() <= 64 && std::isalpha(static_cast<unsigned char>(split[0]));
  for (char c : split) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!ok || split.rfind("models", 0) == 0) {
    throw InputError("--split: expected a name of letters, digits and '_' starting with a letter (BOP: train, val, "
                     "test, optionally _TYPE), not starting with 'models'; got '" + split + "'");
  }
}

}  // namespace

std::string BopExportSummary::one_line() const {
  std::string ids;
  for (int id : obj_ids) {
    if (!ids.empty()) ids += ',';
    ids += std::to_string(id);
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "export-bop: %s/%s: %d scene(s) %06d..%06d, %d images each, objects %s (%d new)%s in %.1f s",
                dataset.string().c_str(), split.c_str(), scenes, first_scene, first_scene + scenes - 1,
                images_per_scene, ids.c_str(), new_objects, depth_rendered ? ", depth rendered (exact)" : "", seconds);
  return buf;
}

BopExportSummary export_bop(const BopExportOptions& options,
                            const std::function<void(const BopExportProgress&)>& progress) {
  const auto t_start = Clock::now();
  check_split(options.split);
  if (options.threads < 0 || options.threads > limits::kMaxThreads) {
    throw InputError("--threads: expected 0 (one per core) .. " + std::to_string(limits::kMaxThreads) + ", got " +
                     std::to_string(options.threads));
  }
  const fs::path seq = options.sequence;
  if (!fs::is_directory(seq)) throw InputError("--sequence: " + seq.string() + ": not a directory (expected a synth sequence)");
  for (const char* f : {"scenario.json", "gt.json"}) {
    if (!fs::is_regular_file(seq / f)) {
      throw InputError(seq.string() + ": no " + std::string(f) +
                       " (export-bop needs a sequence written by lctrack synth: its scenario and ground truth)");
    }
  }
  check_sequence_complete(seq);
  const Scenario sc = load_scenario(seq / "scenario.json");
  const StateFile gt = read_state_file(seq / "gt.json");
  const Mechanism& mech = sc.mechanism;
  const std::string gt_file = (seq / "gt.json").string();
  if (gt.links.size() != mech.links.size()) {
    throw InputError(gt_file + ": links: " + std::to_string(gt.links.size()) + " links, the scenario's mechanism has " +
                     std::to_string(mech.links.size()));
  }
  for (std::size_t k = 0; k < gt.links.size(); ++k) {
    if (gt.links[k] != mech.links[k].name)
      throw InputError(gt_file + ": links[" + std::to_string(k) + "]: '" + gt.links[k] + "', expected '" + mech.links[k].name + "'");
  }
  if (gt.frames.empty()) throw InputError(gt_file + ": frames: empty (expected the frames of the sequence)");
  if (sc.cameras.empty()) throw InputError(seq.string() + "/scenario.json: cameras: none (expected at least one)");
  const int num_cams = static_cast<int>(sc.cameras.size());
  if (options.scene_id < 0 || options.scene_id + num_cams - 1 > 999999) {
    throw InputError("--scene-id: expected 0.." + std::to_string(999999 - (num_cams - 1)) + " (camera c is scene " +
                     "SCENE_ID + c, 6 digits), got " + std::to_string(options.scene_id));
  }
  for (int c = 0; c < num_cams; ++c) {
    const CameraSpec& cs = sc.cameras[static_cast<std::size_t>(c)];
    const std::string where = seq.string() + "/scenario.json: cameras[" + std::to_string(c) + "]";
    if (std::any_of(cs.distortion.begin(), cs.distortion.end(), [](double d) { return d != 0.0; })) {
      throw InputError(where + ".distortion: not zero (BOP's cameras are pinholes: export a sequence synthesised "
                       "without lens distortion)");
    }
    if (cs.camera.K(0, 1) != 0.0) throw InputError(where + ": K has skew (BOP's cam_K is read without it: expected 0)");
  }

  // Objects: every link with a mesh that is drawn.
  std::vector<ObjectModel> objects;
  for (int k = 0; k < mech.num_links(); ++k) {
    const TriMesh& mesh = sc.link_meshes[static_cast<std::size_t>(k)];
    if (mech.links[static_cast<std::size_t>(k)].role == LinkRole::kHidden || mesh.positions.empty()) continue;
    objects.push_back(make_object_model(sc, k));
  }
  if (objects.empty()) throw InputError(seq.string() + "/scenario.json: mechanism: no link with a mesh (nothing to export)");

  // Scenes: refuse an existing one before anything is written.
  const fs::path dataset = fs::absolute(options.dataset).lexically_normal();
  check_output_directory(dataset, "--out");
  const fs::path split_dir = dataset / options.split;
  for (int c = 0; c < num_cams; ++c) {
    const fs::path scene = split_dir / bop::six_digits(options.scene_id + c);
    if (fs::exists(scene) && !options.force) {
      throw InputError("--out: " + scene.string() + ": exists (scene " + std::to_string(options.scene_id + c) +
                       " of camera " + std::to_string(c) + "; --force replaces it, or give another --scene-id)");
    }
  }
  // Frames: a sequence without a manifest (written before synth wrote
  // one) is checked here, before anything is written.
  for (int c = 0; c < num_cams; ++c) {
    const std::string cam = std::to_string(c);
    std::vector<std::string> folders = {image_folder_name(ImageKind::kColour, c), image_folder_name(ImageKind::kMask, c)};
    if (sc.cameras[static_cast<std::size_t>(c)].depth.enabled) folders.push_back(image_folder_name(ImageKind::kDepth, c));
    for (const StateFrame& st : gt.frames) {
      for (const std::string& folder : folders) {
        const fs::path file = seq / folder / frame_file_name(st.index);
        if (!fs::is_regular_file(file)) {
          throw InputError(file.string() + ": missing (gt.json has frame " + std::to_string(st.index) +
                           ": expected its image in every folder of camera " + cam + ")");
        }
      }
    }
  }
  BopExportSummary summary;
  summary.new_objects = register_objects(dataset, mech.name, sc, objects);
  fs::create_directories(split_dir);
  summary.dataset = dataset;
  summary.split = options.split;
  summary.first_scene = options.scene_id;
  summary.scenes = num_cams;
  summary.images_per_scene = static_cast<int>(gt.frames.size());
  for (const ObjectModel& m : objects) summary.obj_ids.push_back(m.obj_id);

  // Depth where the sequence has none: the exact depth of the whole scene
  // (links and dressing), rendered as synth renders its depth images.
  const bool render_depth =
      std::any_of(sc.cameras.begin(), sc.cameras.end(), [](const CameraSpec& cs) { return !cs.depth.enabled; });
  summary.depth_rendered = render_depth;
  std::optional<Scenario> depth_scenario;  // outlives scene_renderer, which refers to it
  std::unique_ptr<SceneRenderer> scene_renderer;
  if (render_depth) {
    depth_scenario = sc;
    for (CameraSpec& cs : depth_scenario->cameras) {
      if (cs.depth.enabled) continue;
      cs.depth.enabled = true;
      cs.depth.noise.enabled = false;
    }
    scene_renderer = std::make_unique<SceneRenderer>(*depth_scenario);
  }

  int max_w = 1, max_h = 1;
  for (const CameraSpec& cs : sc.cameras) {
    max_w = std::max(max_w, cs.camera.width);
    max_h = std::max(max_h, cs.camera.height);
  }
  render::Renderer renderer(max_w, max_h);
  renderer.set_links(render::link_models(mech, sc.link_meshes, sc.link_textures));
  render::RenderOutput buffers;

  const int threads = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  const int frames = static_cast<int>(gt.frames.size());
  const int total = frames * num_cams;
  int done = 0;
  const std::string pid = std::to_string(::getpid());
  for (int c = 0; c < num_cams; ++c) {
    const CameraSpec& cs = sc.cameras[static_cast<std::size_t>(c)];
    const cv::Size size(cs.camera.width, cs.camera.height);
    const int scene_id = options.scene_id + c;
    const fs::path final_dir = split_dir / bop::six_digits(scene_id);
    const fs::path tmp_dir = split_dir / (std::string(".") + bop::six_digits(scene_id) + ".partial." + pid);
    fs::remove_all(tmp_dir);
    for (const char* d : {bop::keys::kRgbDir, bop::keys::kDepthDir, bop::keys::kMaskDir, bop::keys::kMaskVisibDir})
      fs::create_directories(tmp_dir / d);
    try {
      bop::Scene scene;
      scene.scene_id = scene_id;
      scene.camera_index = c;
      scene.camera_name = cs.name;
      scene.sequence = options.sequence.string();
      for (int k = 0; k < mech.num_links(); ++k) {
        bop::SceneLink l;
        l.name = mech.links[static_cast<std::size_t>(k)].name;
        for (std::size_t g = 0; g < objects.size(); ++g) {
          if (objects[g].link != k) continue;
          l.obj_id = objects[g].obj_id;
          l.gt_id = static_cast<int>(g);
          l.T_link_model = SE3::Identity();
          l.T_link_model.translation() = objects[g].center_link_m;
        }
        scene.links.push_back(l);
      }
      const double depth_scale = cs.depth.scale_mm;  // the sequence's, or the rendered depth's: the same spec
      PngWriterPool pool(threads, 4 * threads);
      for (int f = 0; f < frames; ++f) {
        const StateFrame& st = gt.frames[static_cast<std::size_t>(f)];
        const std::string in_name = frame_file_name(st.index);         // the sequence's frame
        const std::string name = bop::six_digits(st.index) + ".png";  // BOP's image id
        fs::copy_file(seq / image_folder_name(ImageKind::kColour, c) / in_name, tmp_dir / bop::keys::kRgbDir / name);
        cv::Mat depth;
        if (cs.depth.enabled) {
          const fs::path src = seq / image_folder_name(ImageKind::kDepth, c) / in_name;
          depth = read_depth_frame(src, size, "scenario.json's camera size");
          fs::copy_file(src, tmp_dir / bop::keys::kDepthDir / name);
        } else {
          depth = scene_renderer->render(st.index, st.T_world_link)[static_cast<std::size_t>(c)].depth;
          pool.submit(tmp_dir / bop::keys::kDepthDir / name, depth);
        }
        const fs::path mask_file = seq / image_folder_name(ImageKind::kMask, c) / in_name;
        const cv::Mat labels = read_label_frame(mask_file, size);

        bop::SceneImage im;
        im.image_id = st.index;
        im.camera = cs.camera;
        im.depth_scale_mm = depth_scale;
        im.frame = st.index;
        im.T_world_base = st.T_world_base;
        im.joints = st.joints;
        im.constraint_deviation_m = st.constraint_deviation_m;
        for (std::size_t g = 0; g < objects.size(); ++g) {
          const ObjectModel& m = objects[g];
          const int k = m.link;
          bop::Instance in;
          in.obj_id = m.obj_id;
          in.T_cam_model = cs.camera.T_cam_world * st.T_world_link[static_cast<std::size_t>(k)] *
                           SE3(Eigen::Translation3d(m.center_link_m));
          Silhouette s = render_alone(renderer, buffers, cs.camera, st.T_world_link, k,
                                      sc.link_meshes[static_cast<std::size_t>(k)]);
          cv::Mat visib = (labels == static_cast<int>(k + 1));  // 0/255
          const int outside = cv::countNonZero(visib & ~s.mask);
          if (outside != 0) {
            throw std::logic_error("export-bop: " + std::to_string(outside) + " pixels of link '" +
                                   mech.links[static_cast<std::size_t>(k)].name + "' in " +
                                   mask_file.string() +
                                   " lie outside its silhouette rendered alone");
          }
          in.px_count_all = s.px_count_all;
          in.px_count_visib = cv::countNonZero(visib);
          in.px_count_valid = cv::countNonZero(s.mask & (depth > 0));
          in.visib_fract = in.px_count_all > 0 ? static_cast<double>(in.px_count_visib) / static_cast<double>(in.px_count_all) : 0.0;
          if (in.px_count_visib > 0) {
            in.bbox_obj = s.bounds.box();
            const cv::Rect r = cv::boundingRect(visib);
            in.bbox_visib = {r.x, r.y, r.width - 1, r.height - 1};
          }
          im.instances.push_back(in);
          pool.submit(tmp_dir / bop::keys::kMaskDir / bop::mask_file_name(st.index, static_cast<int>(g)), s.mask);
          pool.submit(tmp_dir / bop::keys::kMaskVisibDir / bop::mask_file_name(st.index, static_cast<int>(g)), visib);
        }
        scene.images.push_back(std::move(im));
        ++done;
        if (progress) progress({done, total, seconds_since(t_start)});
      }
      pool.finish();
      // The mechanism as its objects' models give it: each link's mesh is its
      // model, scaled back to metres and moved back to the link's origin.
      MechanismModel model = sc.mechanism_model();
      model.link_mesh_files.assign(mech.links.size(), fs::path());
      model.link_mesh_transforms.assign(mech.links.size(), MeshTransform{});
      for (const ObjectModel& m : objects) {
        model.link_mesh_files[static_cast<std::size_t>(m.link)] =
            dataset / bop::keys::kModelsDir / bop::model_file_name(m.obj_id);
        MeshTransform t;
        t.scale = Eigen::Vector3d::Constant(1.0 / kMmPerM);
        t.translation_m = m.center_link_m;
        model.link_mesh_transforms[static_cast<std::size_t>(m.link)] = t;
      }
      bop::write_scene_files(tmp_dir, scene, model);
      // Into place: an earlier scene (--force) is moved aside first.
      const fs::path old_dir = split_dir / (std::string(".") + bop::six_digits(scene_id) + ".replaced." + pid);
      if (fs::exists(final_dir)) {
        if (!options.force) throw InputError("--out: " + final_dir.string() + ": appeared while exporting (another export?)");
        fs::rename(final_dir, old_dir);
      }
      fs::rename(tmp_dir, final_dir);
      fs::remove_all(old_dir);
    } catch (...) {
      std::error_code ec;
      fs::remove_all(tmp_dir, ec);
      throw;
    }
  }
  summary.seconds = seconds_since(t_start);
  return summary;
}

}  // namespace lct::synth
