#include "tracker/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <chrono>
#include <cctype>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.hpp"
#include "core/stopwatch.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/json_read.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/sequence_layout.hpp"
#include "scenarios/sequence_manifest.hpp"
#include "scenarios/state_io.hpp"
#include "scenarios/frame_io.hpp"

namespace lct {
namespace fs = std::filesystem;

namespace {

bool is_frame_name(const fs::path& p) {
  const std::string stem = p.stem().string();
  return p.extension() == ".png" && !stem.empty() &&
         std::all_of(stem.begin(), stem.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

/// PNG files of a camera folder, by frame: numbered names (NNNNNN.png) must
/// run 0..N-1 without a gap; other names are taken in sorted order.
std::vector<fs::path> list_frames(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_regular_file() || e.is_symlink())
      if (e.path().extension() == ".png") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(folder.string() + ": expected PNG frames (000000.png, ...), found none");
  if (!std::all_of(files.begin(), files.end(), is_frame_name)) return files;
  std::map<int, fs::path> by_index;
  for (const auto& f : files) {
    // Digits that overflow an int parse to nothing: out of range too.
    const std::optional<int> index = parse_frame_file_name(f.filename().string());
    if (!index || *index >= limits::kMaxFrames) {
      throw InputError(f.string() + ": frame number " + f.stem().string() + " is out of range (expected 0.." +
                       std::to_string(limits::kMaxFrames - 1) + ")");
    }
    by_index[*index] = f;
  }
  const int last = by_index.rbegin()->first;
  std::vector<fs::path> out;
  for (int i = 0; i <= last; ++i) {
    auto it = by_index.find(i);
    if (it == by_index.end()) {
      throw InputError((folder / frame_file_name(i)).string() + ": missing frame " + std::to_string(i) +
                       " (the folder has frames up to " + std::to_string(last) + ")");
    }
    out.push_back(it->second);
  }
  return out;
}

bool has_distortion(const std::vector<double>& d) {
  return std::any_of(d.begin(), d.end(), [](double v) { return v != 0.0; });
}

}  // namespace

Sequence::Sequence(const SequenceOptions& options) : options_(options) {
  if (options_.prefetch_threads < 1)
    throw InputError("--decode-threads: expected at least 1 decoding thread, got " + std::to_string(options_.prefetch_threads));
  if (options_.prefetch_depth < 1) throw InputError("sequence prefetch depth: expected ≥ 1");
  if (!fs::is_directory(options_.dir))
    throw InputError(options_.dir.string() + ": expected a sequence directory");
  // A synthesised sequence unfinished or changed since: refused before any of its files is read.
  check_sequence_complete(options_.dir);
  find_images();
  load_calibration();
  find_depth();
  load_model();
  load_init();
  start_prefetch();
}

Sequence::~Sequence() {
  stop_ = true;  // queued frames are skipped, frames being decoded finish
  pool_.reset();
}

void Sequence::find_images() {
  std::vector<fs::path> folders;
  for (int c = 0;; ++c) {
    const fs::path f = options_.dir / image_folder_name(ImageKind::kColour, c);
    if (!fs::is_directory(f)) break;
    folders.push_back(f);
  }
  if (folders.empty() && fs::is_directory(options_.dir / "left")) {
    folders.push_back(options_.dir / "left");
    if (fs::is_directory(options_.dir / "right")) folders.push_back(options_.dir / "right");
  }
  if (folders.empty())
    throw InputError(options_.dir.string() + ": expected image folders cam0/, cam1/ (or left/, right/)");
  for (const auto& f : folders) image_files_.push_back(list_frames(f));
  num_frames_ = static_cast<int>(image_files_[0].size());
  for (std::size_t c = 1; c < image_files_.size(); ++c) {
    const int n = static_cast<int>(image_files_[c].size());
    if (n == num_frames_) continue;
    const std::size_t shorter = n < num_frames_ ? c : 0;
    const int k = std::min(n, num_frames_);
    throw InputError(folders[shorter].string() + ": missing frame " + std::to_string(k) + " (" +
                     folders[0].string() + " has " + std::to_string(num_frames_) + " frames, " +
                     folders[c].string() + " has " + std::to_string(n) + ")");
  }
}

void Sequence::load_calibration() {
  const fs::path yaml = options_.dir / "calib.yaml";
  const fs::path intr = options_.dir / "intrinsics.yml", extr = options_.dir / "extrinsics.yml";
  if (fs::exists(yaml)) {
    if (options_.calib_unit) {
      throw InputError(yaml.string() + ": is in metres by contract; --calib-unit " + calib_unit_symbol(*options_.calib_unit) +
                       " applies to a stereo_calib recording's extrinsics.yml (expected no --calib-unit with calib.yaml)");
    }
    calib_ = read_calib_yaml(yaml);
  } else if (fs::exists(intr) && fs::exists(extr)) {
    const cv::Mat first = decode(image_files_[0][0]);
    calib_ = read_stereo_calib(intr, extr, first.cols, first.rows, options_.calib_unit.value_or(CalibUnit::kMetre));
  } else {
    throw InputError((options_.dir / "calib.yaml").string() +
                     ": missing (expected calib.yaml, or intrinsics.yml and extrinsics.yml of stereo_calib)");
  }
  const fs::path calib_file = fs::exists(yaml) ? yaml : intr;
  if (static_cast<int>(calib_.cameras.size()) != num_cameras())
    throw InputError(calib_file.string() + ": num_cameras: the calibration has " +
                     std::to_string(calib_.cameras.size()) + " camera(s), the sequence has " +
                     std::to_string(num_cameras()) + " image folder(s)");
  for (int c = 0; c < num_cameras(); ++c) {
    cameras_.push_back(calib_.pinhole(c));
    const CalibratedCamera& cc = calib_.cameras[c];
    cv::Mat m1, m2;
    if (has_distortion(cc.D)) {
      needs_undistortion_ = true;
      cv::Mat K;
      cv::eigen2cv(cc.K, K);
      const cv::Mat D = cv::Mat(cc.D, true).reshape(1, 1);
      cv::initUndistortRectifyMap(K, D, cv::Mat(), K, image_size(), CV_16SC2, m1, m2);
    }
    map1_.push_back(m1);
    map2_.push_back(m2);
  }
  // Frame 0 of every camera is decoded now so that a wrong size fails early.
  for (int c = 0; c < num_cameras(); ++c) decode(image_files_[c][0]);
}

bool Sequence::any_depth() const {
  return std::any_of(depth_files_.begin(), depth_files_.end(), [](const auto& f) { return !f.empty(); });
}

void Sequence::find_depth() {
  const fs::path yaml = options_.dir / "calib.yaml";
  depth_files_.resize(num_cameras());
  depth_rays_.resize(num_cameras());
  for (int c = 0; c < num_cameras(); ++c) {
    const fs::path folder = options_.dir / image_folder_name(ImageKind::kDepth, c);
    const std::optional<DepthCalibration>& d = calib_.cameras[c].depth;
    if (!d) {
      if (fs::is_directory(folder))
        throw InputError(folder.string() + ": depth images without a scale (expected depth_scale_mm_" +
                         std::to_string(c) + " in " + yaml.string() + ")");
      continue;
    }
    if (!fs::is_directory(folder))
      throw InputError(folder.string() + ": missing (" + yaml.string() + " has depth_scale_mm_" + std::to_string(c) +
                       ", so the depth images are expected there)");
    depth_files_[c] = list_frames(folder);
    const int n = static_cast<int>(depth_files_[c].size());
    if (n != num_frames_)
      throw InputError(folder.string() + ": " + std::to_string(n) + " depth frames, expected one per colour frame (" +
                       std::to_string(num_frames_) + ")");
    if (!d->registered) {
      // The undistorted normalised coordinates of every depth pixel, once.
      std::vector<cv::Point2f> px;
      px.reserve(static_cast<std::size_t>(d->image_width) * d->image_height);
      for (int v = 0; v < d->image_height; ++v)
        for (int u = 0; u < d->image_width; ++u) px.emplace_back(static_cast<float>(u), static_cast<float>(v));
      cv::Mat K, D;
      cv::eigen2cv(d->K, K);
      if (!d->D.empty()) D = cv::Mat(d->D, true).reshape(1, 1);
      std::vector<cv::Point2f> xy;
      cv::undistortPoints(px, xy, K, D);
      depth_rays_[c] = cv::Mat(xy, true).reshape(2, d->image_height);
    }
    decode_depth(c, depth_files_[c][0]);
  }
}

cv::Mat Sequence::decode_depth(int camera, const fs::path& file) const {
  const DepthCalibration& d = *calib_.cameras[camera].depth;
  return d.registered ? read_depth_frame(file, image_size(), "registered to the colour image")
                      : read_depth_frame(file, {d.image_width, d.image_height}, "depth_image_width/height");
}

void Sequence::depth_to_camera(int camera, const cv::Mat& raw, cv::Mat* out) const {
  if (raw.empty()) {
    out->release();
    return;
  }
  const DepthCalibration& d = *calib_.cameras[camera].depth;
  const double to_m = d.scale_mm * 1e-3;
  if (d.registered) {
    if (map1_[camera].empty()) {
      raw.convertTo(*out, CV_32F, to_m);
      return;
    }
    cv::Mat remapped;
    cv::remap(raw, remapped, map1_[camera], cv::Mat(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
    remapped.convertTo(*out, CV_32F, to_m);
    return;
  }
  // A depth camera of its own: every measured point into the colour
  // camera's ideal pinhole, the nearest winning each pixel. A point covers
  // the colour pixels one depth pixel spans at that scale (no holes from a
  // coarser depth camera); a nearer surface still wins where it is drawn.
  const PinholeCamera& cam = cameras_[camera];
  out->create(cam.height, cam.width, CV_32FC1);
  out->setTo(0.0f);
  const SE3 T_cam_depth = d.T_depth_cam.inverse();
  const Mat3 R = T_cam_depth.linear();
  const Vec3 t = T_cam_depth.translation();
  const int splat = std::max(1, static_cast<int>(std::ceil(cam.K(0, 0) / d.K(0, 0) - 1e-9)));
  const cv::Mat& rays = depth_rays_[camera];
  for (int v = 0; v < raw.rows; ++v) {
    const auto* z_row = raw.ptr<std::uint16_t>(v);
    const auto* ray = rays.ptr<cv::Vec2f>(v);
    for (int u = 0; u < raw.cols; ++u) {
      if (z_row[u] == 0) continue;
      const double z = z_row[u] * to_m;
      const Vec3 p = R * Vec3(ray[u][0] * z, ray[u][1] * z, z) + t;
      if (!(p.z() > 0.0)) continue;
      const Eigen::Vector2d uv = cam.project_camera(p);
      if (!(uv.x() > -splat && uv.x() < cam.width + splat && uv.y() > -splat && uv.y() < cam.height + splat)) continue;
      const int x0 = static_cast<int>(std::lround(uv.x() - 0.5 * (splat - 1)));
      const int y0 = static_cast<int>(std::lround(uv.y() - 0.5 * (splat - 1)));
      for (int y = std::max(0, y0); y < std::min(cam.height, y0 + splat); ++y) {
        float* o = out->ptr<float>(y);
        for (int x = std::max(0, x0); x < std::min(cam.width, x0 + splat); ++x)
          if (o[x] == 0.0f || p.z() < o[x]) o[x] = static_cast<float>(p.z());
      }
    }
  }
}

void Sequence::load_model() {
  const fs::path seq_scenario = options_.dir / "scenario.json";
  if (options_.model.empty()) {
    if (!fs::exists(seq_scenario))
      throw InputError(seq_scenario.string() + ": missing (or give the model with --model FILE)");
    scenario_ = load_scenario(seq_scenario);
    return;
  }
  if (!fs::exists(options_.model)) throw InputError(options_.model.string() + ": --model file not found");
  const auto root = json_read::parse_file(options_.model);
  const bool has_format = root.is_object() && root.contains("format");
  const std::string format = has_format && root["format"].is_string() ? root["format"].get<std::string>() : std::string();
  // By format family, so that another version gets its reader's message.
  const auto is = [&](const char* family) { return format.rfind(family, 0) == 0; };
  if (is("lctrack-model")) {
    // Mechanism and tracker options: the sequence's scenario.json plays no part.
    scenario_ = load_tracking_model(options_.model);
  } else if (is("lctrack-mechanism")) {
    std::vector<std::string> warnings;
    MechanismModel model = load_mechanism(options_.model, &warnings);
    if (fs::exists(seq_scenario)) scenario_ = load_scenario(seq_scenario);
    else scenario_.name = model.mechanism.name;
    scenario_.set_mechanism_model(std::move(model));
    scenario_.warnings.insert(scenario_.warnings.end(), warnings.begin(), warnings.end());
  } else if (is("lctrack-scenario")) {
    scenario_ = load_scenario(options_.model);
  } else {
    throw InputError(options_.model.string() + ": format: expected \"" + kMechanismFormat + "\", \"" +
                     kTrackingModelFormat + "\" or \"" + kScenarioFormat + "\" (--model), got " +
                     (!has_format ? std::string("none")
                      : root["format"].is_string() ? "\"" + format + "\""
                                                   : std::string("a JSON ") + root["format"].type_name()));
  }
}

void Sequence::load_init() {
  const fs::path init = init_file();
  if (!options_.init.empty() && !fs::is_regular_file(init))
    throw InputError("--init: " + init.string() + ": expected a frame-0 state file (lctrack-init/1 or a state file)");
  if (!fs::exists(init)) throw InputError(init.string() + ": missing (the frame-0 state is required)");
  init_state_ = read_initial_state(init, scenario_.mechanism);
}

cv::Mat Sequence::decode(const fs::path& file) const {
  // Before the calibration is read (a stereo_calib recording takes its size
  // from frame 0) any size within the limits.
  return read_colour_frame(file, calib_.image_width > 0 ? image_size() : cv::Size());
}

void Sequence::start_prefetch() {
  pool_ = std::make_unique<ThreadPool>(options_.prefetch_threads);
  for (int index = 0; index < std::min(num_frames_, options_.prefetch_depth); ++index)
    pool_->submit([this, index] { prefetch(index); });
}

void Sequence::prefetch(int index) {
  if (stop_) return;
  SequenceFrame frame;
  frame.index = index;
  std::exception_ptr failure;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_ms();
  try {
    for (int c = 0; c < num_cameras(); ++c) frame.images.push_back(decode(image_files_[c][index]));
    if (any_depth() && read_depth_)
      for (int c = 0; c < num_cameras(); ++c)
        frame.depth.push_back(has_depth(c) ? decode_depth(c, depth_files_[c][index]) : cv::Mat());
  } catch (...) {
    failure = std::current_exception();
  }
  frame.decode_ms = ms_since(t0);
  frame.decode_cpu_ms = thread_cpu_ms() - cpu0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failure) errors_[index] = failure;
    ready_[index] = std::move(frame);
  }
  cv_ready_.notify_all();
}

bool Sequence::next(SequenceFrame* frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (next_consume_ >= num_frames_) return false;
  const int index = next_consume_;
  cv_ready_.wait(lock, [&] { return ready_.count(index) != 0; });
  auto err = errors_.find(index);
  if (err != errors_.end()) std::rethrow_exception(err->second);
  *frame = std::move(ready_[index]);
  ready_.erase(index);
  ++next_consume_;
  lock.unlock();
  const int ahead = index + options_.prefetch_depth;
  if (ahead < num_frames_) pool_->submit([this, ahead] { prefetch(ahead); });
  return true;
}

void Sequence::undistort(int camera, const cv::Mat& raw, cv::Mat* out) const {
  if (map1_[camera].empty()) {
    *out = raw;
    return;
  }
  cv::remap(raw, *out, map1_[camera], map2_[camera], cv::INTER_LINEAR, cv::BORDER_REPLICATE);
}

}  // namespace lct
