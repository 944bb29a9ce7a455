#include "synth/synthesizer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>


#include "core/error.hpp"
#include "scenarios/calib_io.hpp"
#include "scenarios/ground_truth.hpp"
#include "render/osmesa_context.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/mesh_io.hpp"
#include "scenarios/state_io.hpp"
#include "synth/png_writer.hpp"
#include "synth/scene.hpp"

namespace lct::synth {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

static_assert(limits::kMaxImageSide <= render::kMaxFramebufferSize, "every accepted image size must be renderable");

std::string limit_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string frame_name(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d.png", frame);
  return buf;
}

bool is_directory_empty(const fs::path& dir) { return fs::is_directory(dir) && fs::directory_iterator(dir) == fs::directory_iterator(); }

/// The sequence's own copy of the scenario: meshes copied into DIR/meshes so
/// the directory is self-contained. A self-contained mesh file becomes
/// meshes/<link>_<file>; a mesh that needs other files (a .gltf and its
/// external buffers) gets its own folder meshes/<link>/, where the files keep
/// the names the mesh gives them, so links cannot overwrite each other's.
Scenario sequence_scenario(const Scenario& scenario, const fs::path& out) {
  Scenario copy = scenario;
  for (std::size_t k = 0; k < copy.link_mesh_files.size(); ++k) {
    const fs::path& src = copy.link_mesh_files[k];
    if (src.empty()) continue;
    const std::string& link = copy.mechanism.links[k].name;
    copy.link_mesh_files[k] = mesh_dependencies(src).empty() ? out / "meshes" / (link + "_" + src.filename().string())
                                                             : out / "meshes" / link / src.filename();
  }
  return copy;
}

/// Copies each link's mesh file, and every file it needs, to where
/// sequence_scenario placed it.
void copy_mesh_files(const Scenario& scenario, const Scenario& seq, const fs::path& out) {
  fs::create_directories(out / "meshes");
  for (std::size_t k = 0; k < scenario.link_mesh_files.size(); ++k) {
    const fs::path& src = scenario.link_mesh_files[k];
    if (src.empty()) continue;
    const fs::path& dst = seq.link_mesh_files[k];
    write_text_atomic(dst, read_mesh_bytes(src));
    for (const fs::path& dep : mesh_dependencies(src)) {
      write_text_atomic(dst.parent_path() / dep, read_mesh_bytes(src.parent_path() / dep));
    }
  }
}

void remove_previous_outputs(const fs::path& out) {
  for (const char* f : {"scenario.json", "calib.yaml", "init.json", "gt.json"}) fs::remove(out / f);
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() &&
        (name.rfind("cam", 0) == 0 || name.rfind("mask", 0) == 0 || name.rfind("depth", 0) == 0 || name == "meshes")) {
      fs::remove_all(entry.path());
    }
  }
}

}  // namespace

void apply_overrides(Scenario& scenario, const SynthOverrides& o) {
  if (o.frames) {
    if (*o.frames < 1 || *o.frames > limits::kMaxFrames) {
      throw InputError("--frames: expected 1.." + std::to_string(limits::kMaxFrames) + " frames, got " + std::to_string(*o.frames));
    }
    scenario.motion.frames = *o.frames;
  }
  if (o.width || o.height) {
    const int w = o.width.value_or(scenario.cameras.at(0).camera.width);
    const int h = o.height.value_or(scenario.cameras.at(0).camera.height);
    if (w < 1 || h < 1 || w > limits::kMaxImageSide || h > limits::kMaxImageSide) {
      throw InputError("--size: expected 1.." + std::to_string(limits::kMaxImageSide) + " pixels per side, got " + std::to_string(w) +
                       "x" + std::to_string(h));
    }
    for (CameraSpec& c : scenario.cameras) {
      // Scale about the pixel-centre convention: x' + 0.5 = s (x + 0.5).
      const double sx = static_cast<double>(w) / c.camera.width, sy = static_cast<double>(h) / c.camera.height;
      Mat3& K = c.camera.K;
      K(0, 0) *= sx;
      K(0, 1) *= sx;
      K(0, 2) = (K(0, 2) + 0.5) * sx - 0.5;
      K(1, 1) *= sy;
      K(1, 2) = (K(1, 2) + 0.5) * sy - 0.5;
      c.camera.width = w;
      c.camera.height = h;
    }
  }
  if (o.seed) scenario.scene.seed = *o.seed;
  if (o.background) scenario.scene.background = *o.background;
  if (o.distractors) {
    if (*o.distractors < 0 || *o.distractors > limits::kMaxDistractors) {
      throw InputError("--distractors: expected 0.." + std::to_string(limits::kMaxDistractors) + ", got " + std::to_string(*o.distractors));
    }
    scenario.scene.distractors = *o.distractors;
  }
  if (o.occluder) scenario.scene.occluder.enabled = *o.occluder;
  if (o.noise_sigma) {
    if (!std::isfinite(*o.noise_sigma) || *o.noise_sigma < 0.0 || *o.noise_sigma > limits::kMaxNoiseSigma8bit) {
      throw InputError("--noise: expected a sigma in grey levels in [0, " + limit_text(limits::kMaxNoiseSigma8bit) + "]");
    }
    scenario.scene.noise_sigma = *o.noise_sigma;
  }
  if (o.blur_sigma_px) {
    if (!std::isfinite(*o.blur_sigma_px) || *o.blur_sigma_px < 0.0 || *o.blur_sigma_px > limits::kMaxBlurSigmaPx) {
      throw InputError("--blur: expected a sigma in pixels in [0, " + limit_text(limits::kMaxBlurSigmaPx) + "]");
    }
    scenario.scene.blur_sigma_px = *o.blur_sigma_px;
  }
  if (o.distortion) {
    const std::size_t n = o.distortion->size();
    if (!is_opencv_distortion_size(n)) {
      throw InputError("--distortion: expected 4, 5, 8, 12 or 14 comma-separated OpenCV coefficients, got " + std::to_string(n));
    }
    for (double d : *o.distortion) {
      if (!std::isfinite(d)) throw InputError("--distortion: expected finite coefficients");
    }
    for (CameraSpec& c : scenario.cameras) c.distortion = *o.distortion;
  }
  if (o.depth) {
    for (CameraSpec& c : scenario.cameras) c.depth.enabled = *o.depth;
  }
}

std::string SynthSummary::one_line() const {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "synth: wrote %d of %d frames in %.1f s (%.1f frames/s; ground truth %.2f s, render %.2f s, "
                "dressing %.2f s, PNG encode+write %.2f s summed over threads)",
                frames_written, frames_total, seconds, seconds > 0 ? frames_written / seconds : 0.0,
                ground_truth_seconds, render_seconds, dressing_seconds, encode_seconds);
  return buf;
}

SynthSummary synthesize(const Scenario& scenario, const SynthOptions& options,
                        const std::function<void(const SynthProgress&)>& progress) {
  const auto t_start = Clock::now();
  if (options.shard_count < 1 || options.shard_index < 0 || options.shard_index >= options.shard_count) {
    throw InputError("--shard: expected I/N with 0 <= I < N");
  }
  const fs::path& out = options.out;
  if (out.empty()) throw InputError("--out: expected a directory");
  check_output_directory(out, "--out");

  // Everything is validated before the first write: the output directory
  // must be empty, hold shards of this very sequence, or be overwritten with
  // --force; the cameras must share one size and be renderable, and the
  // encoder threads must start.
  const Scenario seq = sequence_scenario(scenario, out);
  bool clear_previous = false;
  if (fs::exists(out) && !is_directory_empty(out)) {
    bool same_sequence = false;
    if (options.shard_count > 1 && fs::exists(out / "scenario.json")) {
      same_sequence = read_text_file(out / "scenario.json") == scenario_text(seq, out / "scenario.json");
    }
    if (!same_sequence) {
      if (!options.force) {
        throw InputError("--out: " + out.string() +
                         " is not empty and holds no shard of this sequence (use --force to overwrite it)");
      }
      clear_previous = options.shard_count == 1;
    }
  }
  SynthSummary summary;
  summary.frames_total = scenario.motion.frames;

  // Ground truth of every frame (each frame solved from the same deterministic
  // guess, so shards agree bit for bit); every shard writes the same gt.json.
  auto t0 = Clock::now();
  StateFile gt = make_state_file(scenario.mechanism);
  gt.frames.reserve(static_cast<std::size_t>(scenario.motion.frames));
  for (int f = 0; f < scenario.motion.frames; ++f) {
    gt.frames.push_back(make_state_frame(scenario.mechanism, ground_truth_state(scenario, f), f));
  }
  summary.ground_truth_seconds = seconds_since(t0);

  const Calibration calibration = calibration_from_scenario(scenario);
  SceneRenderer scene(scenario);
  const int threads = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  PngWriterPool pool(threads, 4 * threads);

  fs::create_directories(out);
  if (clear_previous) remove_previous_outputs(out);
  copy_mesh_files(scenario, seq, out);
  save_scenario(seq, out / "scenario.json");
  write_calib_yaml(calibration, out / "calib.yaml");
  StateFile init = make_state_file(scenario.mechanism);
  init.frames = {gt.frames.front()};
  write_state_file(init, out / "init.json");
  write_state_file(gt, out / "gt.json");

  const int num_cameras = static_cast<int>(scenario.cameras.size());
  for (int c = 0; c < num_cameras; ++c) {
    fs::create_directories(out / ("cam" + std::to_string(c)));
    fs::create_directories(out / ("mask" + std::to_string(c)));
    if (scenario.cameras[static_cast<std::size_t>(c)].depth.enabled) fs::create_directories(out / ("depth" + std::to_string(c)));
  }

  int frames_in_shard = 0;
  for (int f = options.shard_index; f < scenario.motion.frames; f += options.shard_count) ++frames_in_shard;
  int done = 0;
  for (int f = options.shard_index; f < scenario.motion.frames; f += options.shard_count) {
    const std::vector<CameraImages> images = scene.render(f, gt.frames[static_cast<std::size_t>(f)].T_world_link);
    for (int c = 0; c < num_cameras; ++c) {
      pool.submit(out / ("cam" + std::to_string(c)) / frame_name(f), images[c].color);
      pool.submit(out / ("mask" + std::to_string(c)) / frame_name(f), images[c].mask);
      if (!images[c].depth.empty()) pool.submit(out / ("depth" + std::to_string(c)) / frame_name(f), images[c].depth);
    }
    ++done;
    if (progress) progress({done, frames_in_shard, seconds_since(t_start)});
  }
  pool.finish();
  summary.frames_written = done;
  summary.render_seconds = scene.render_seconds();
  summary.dressing_seconds = scene.dressing_seconds();
  summary.encode_seconds = pool.busy_seconds();
  summary.seconds = seconds_since(t_start);
  return summary;
}

}  // namespace lct::synth
