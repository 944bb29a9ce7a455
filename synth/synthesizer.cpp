#include "synth/synthesizer.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>


#include "core/error.hpp"
#include "core/stopwatch.hpp"
#include "scenarios/calib_io.hpp"
#include "scenarios/ground_truth.hpp"
#include "render/osmesa_context.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/mesh_io.hpp"
#include "scenarios/sequence_layout.hpp"
#include "scenarios/sequence_manifest.hpp"
#include "scenarios/state_io.hpp"
#include "synth/png_writer.hpp"
#include "synth/scene.hpp"

namespace lct::synth {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

static_assert(limits::kMaxImageSide <= render::kMaxFramebufferSize, "every accepted image size must be renderable");

std::string limit_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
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

/// The files every shard writes, outside the frame folders.
constexpr const char* kCommonFiles[] = {"scenario.json", "calib.yaml", "init.json", "gt.json"};

void remove_previous_outputs(const fs::path& out) {
  for (const char* f : kCommonFiles) fs::remove(out / f);
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && (is_image_folder_name(name) || name == "meshes")) {
      fs::remove_all(entry.path());
    } else if (!entry.is_directory() && is_manifest_name(name)) {
      fs::remove(entry.path());
    }
  }
}

/// Another shard of this shard count that is starting at the same moment
/// writes its in-progress manifest first and scenario.json a moment later
/// (after meshes/): a shard that finds the directory in that state waits for
/// the scenario.json to compare, for as long as the newest such manifest is
/// less than kStartingShardSeconds old. Without the wait, two shards started
/// together into one directory (GNU parallel, a Slurm array) could refuse
/// each other as "holds no shard of this sequence".
constexpr double kStartingShardSeconds = 60.0;

void wait_for_starting_shard(const fs::path& out, int shard_count) {
  using FileClock = fs::file_time_type::clock;
  for (;;) {
    if (fs::exists(out / "scenario.json")) return;
    bool starting = false;
    for (int i = 0; i < shard_count && !starting; ++i) {
      std::error_code ec;
      const fs::file_time_type t = fs::last_write_time(manifest_path(out, i, shard_count), ec);
      starting = !ec && std::chrono::duration<double>(FileClock::now() - t).count() < kStartingShardSeconds;
    }
    if (!starting) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

/// A shard run: the manifests of other shard counts (an earlier run of the
/// directory, split otherwise) no longer describe it.
void remove_other_shard_counts(const fs::path& out, int shard_count) {
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() || !is_manifest_name(name)) continue;
    bool ours = false;
    for (int i = 0; i < shard_count && !ours; ++i) ours = name == manifest_path(out, i, shard_count).filename().string();
    if (!ours) stale.push_back(entry.path());
  }
  for (const fs::path& p : stale) fs::remove(p);
}

/// True when the temporary NAME.tmp.PID.N was made by a process that is
/// still running on this machine (another shard writing the common files).
bool written_by_live_process(const std::string& name) {
  const std::optional<TemporaryName> tmp = parse_temporary_name(name);
  if (!tmp || tmp->pid == static_cast<long>(::getpid())) return false;
  return ::kill(static_cast<pid_t>(tmp->pid), 0) == 0 || errno == EPERM;
}

/// --resume: removes the temporaries (NAME.tmp.PID.N) a killed run of this
/// shard left behind: of the common files, meshes/, its manifest and its
/// frames. Those of other shards' frames are theirs (they may be running),
/// and so are the common files' and meshes' of a process still running
/// (another shard of the sequence, started at the same time).
int remove_stray_temporaries(const fs::path& out, int shard_index, int shard_count) {
  const auto final_name = [](const std::string& name) {
    const std::optional<TemporaryName> tmp = parse_temporary_name(name);
    return tmp ? tmp->final_name : std::string();
  };
  const std::string manifest_name = manifest_path(out, shard_index, shard_count).filename().string();
  std::vector<fs::path> stray;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory()) {
      const bool frames = is_image_folder_name(name);
      if (!frames && name != "meshes") continue;
      for (const auto& inner : fs::directory_iterator(entry.path())) {
        const std::string base = final_name(inner.path().filename().string());
        if (base.empty() || inner.is_directory()) continue;
        const std::optional<int> f = parse_frame_file_name(base);
        if (frames ? (f && *f % shard_count == shard_index) : !written_by_live_process(inner.path().filename().string())) {
          stray.push_back(inner.path());
        }
      }
      continue;
    }
    const std::string base = final_name(name);
    if (base.empty()) continue;
    bool ours = base == manifest_name;
    for (const char* c : kCommonFiles) ours = ours || (base == c && !written_by_live_process(name));
    if (ours) stray.push_back(entry.path());
  }
  for (const fs::path& p : stray) fs::remove(p);
  return static_cast<int>(stray.size());
}

/// One image file of a frame: its path relative to the sequence directory,
/// and which camera's which image it holds.
struct FrameFile {
  enum Image { kColor, kMask, kDepth };
  std::string path;
  std::size_t camera;
  Image image;
};

/// The files of frame f, in the order the manifest lists them: the one list
/// that rendering, resuming and the manifest share.
std::vector<FrameFile> frame_files(const Scenario& scenario, int f) {
  std::vector<FrameFile> files;
  const std::string name = frame_file_name(f);
  for (std::size_t c = 0; c < scenario.cameras.size(); ++c) {
    const int i = static_cast<int>(c);
    files.push_back({image_folder_name(ImageKind::kColour, i) + "/" + name, c, FrameFile::kColor});
    files.push_back({image_folder_name(ImageKind::kMask, i) + "/" + name, c, FrameFile::kMask});
    if (scenario.cameras[c].depth.enabled)
      files.push_back({image_folder_name(ImageKind::kDepth, i) + "/" + name, c, FrameFile::kDepth});
  }
  return files;
}

/// The complete manifest of a shard: every file it wrote, with its size
/// (one stat each, after the last write).
SequenceManifest complete_manifest(const Scenario& scenario, const Scenario& seq, const SynthOptions& options) {
  SequenceManifest m;
  m.status = ManifestStatus::kComplete;
  m.frames_total = scenario.motion.frames;
  m.shard_index = options.shard_index;
  m.shard_count = options.shard_count;
  m.frames_in_shard = shard_frame_count(m.frames_total, m.shard_index, m.shard_count);
  std::vector<std::string> paths(std::begin(kCommonFiles), std::end(kCommonFiles));
  for (std::size_t k = 0; k < scenario.link_mesh_files.size(); ++k) {
    if (scenario.link_mesh_files[k].empty()) continue;
    const fs::path& dst = seq.link_mesh_files[k];
    paths.push_back(dst.lexically_relative(options.out).generic_string());
    for (const fs::path& dep : mesh_dependencies(scenario.link_mesh_files[k])) {
      paths.push_back((dst.parent_path() / dep).lexically_relative(options.out).generic_string());
    }
  }
  for (int f = options.shard_index; f < scenario.motion.frames; f += options.shard_count) {
    for (FrameFile& file : frame_files(scenario, f)) paths.push_back(std::move(file.path));
  }
  m.files.reserve(paths.size());
  for (std::string& p : paths) {
    std::error_code ec;
    const std::uintmax_t bytes = fs::file_size(options.out / p, ec);
    if (ec) throw std::runtime_error("cannot stat " + (options.out / p).string() + " for its manifest: " + ec.message());
    m.files.push_back({std::move(p), bytes});
  }
  return m;
}

/// --resume: the directory must hold this shard's manifest and this run's
/// scenario.json; returns the manifest. Throws InputError naming what differs.
SequenceManifest check_resumable(const Scenario& scenario, const Scenario& seq, const SynthOptions& options) {
  const fs::path& out = options.out;
  const fs::path manifest_file = manifest_path(out, options.shard_index, options.shard_count);
  const std::string shard = options.shard_count > 1 ? " of shard " + std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count) : "";
  if (!fs::is_directory(out)) throw InputError("--resume: " + out.string() + ": no such directory (expected the output of a killed synth to continue)");
  if (!fs::exists(manifest_file)) {
    throw InputError("--resume: " + manifest_file.string() + ": missing (expected the in-progress manifest" + shard +
                     " that a killed synth leaves; nothing to resume: run without --resume, with --force to overwrite)");
  }
  const SequenceManifest m = read_manifest(manifest_file);
  const fs::path scenario_file = out / "scenario.json";
  if (!fs::exists(scenario_file)) {
    throw InputError("--resume: " + scenario_file.string() + ": missing (the run was killed before any frame was written: run again with --force)");
  }
  const std::string diff = scenario_text_difference(read_text_file(scenario_file), scenario_text(seq, scenario_file), scenario_file.string());
  if (!diff.empty()) {
    throw InputError("--resume: " + scenario_file.string() + ": differs from this run's scenario: " + diff +
                     " (expected the --scenario, --preset and overrides of the killed run)");
  }
  if (m.frames_total != scenario.motion.frames) {
    throw InputError("--resume: " + manifest_file.string() + ": frames_total: " + std::to_string(m.frames_total) + ", expected " +
                     std::to_string(scenario.motion.frames) + " (this run's --frames)");
  }
  return m;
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
    if (w < limits::kMinImageSide || h < limits::kMinImageSide || w > limits::kMaxImageSide || h > limits::kMaxImageSide) {
      throw InputError("--size: expected " + std::to_string(limits::kMinImageSide) + ".." + std::to_string(limits::kMaxImageSide) +
                       " pixels per side, got " + std::to_string(w) + "x" + std::to_string(h));
    }
    // The same aspect (to the pixel), else the scaled pixels are not square.
    for (std::size_t i = 0; i < scenario.cameras.size(); ++i) {
      const CameraSpec& c = scenario.cameras[i];
      const std::string name = c.name.empty() ? "cameras[" + std::to_string(i) + "]" : c.name;
      const double exact_h = static_cast<double>(w) * c.camera.height / c.camera.width;
      if (std::abs(h - exact_h) < 1.0) continue;
      const int keep_h = static_cast<int>(std::lround(exact_h));
      const int keep_w = static_cast<int>(std::lround(static_cast<double>(h) * c.camera.width / c.camera.height));
      throw InputError("--size: " + std::to_string(w) + "x" + std::to_string(h) + " has another aspect than camera " + name + "'s " +
                       std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) +
                       ": scaling would make its pixels non-square (fx " + limit_text(c.camera.K(0, 0) * w / c.camera.width) + ", fy " +
                       limit_text(c.camera.K(1, 1) * h / c.camera.height) + "); expected the same aspect, e.g. " + std::to_string(w) + "x" +
                       std::to_string(keep_h) + " or " + std::to_string(keep_w) + "x" + std::to_string(h) +
                       ", or change cameras[*].image_size and the intrinsics in the scenario");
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
    for (std::size_t i = 0; i < scenario.cameras.size(); ++i) {
      CameraSpec& c = scenario.cameras[i];
      c.distortion = *o.distortion;
      const LensCheck lens = check_lens_distortion(c.distortion, c.camera.K, c.camera.width, c.camera.height);
      if (!lens.error.empty()) throw InputError("--distortion: cameras[" + std::to_string(i) + "]: " + lens.error);
      if (!lens.warning.empty()) scenario.warnings.push_back("--distortion: cameras[" + std::to_string(i) + "]: " + lens.warning);
    }
  }
  if (o.depth) {
    for (CameraSpec& c : scenario.cameras) c.depth.enabled = *o.depth;
  }
}

std::string SynthSummary::one_line() const {
  if (already_complete) {
    return "synth: " + manifest.string() + " says complete: nothing to resume, nothing written (" + std::to_string(frames_skipped) +
           " frames present)";
  }
  char skipped[96] = "";
  if (frames_skipped > 0) std::snprintf(skipped, sizeof(skipped), " (resumed: %d frames already present, skipped)", frames_skipped);
  char buf[640];
  std::snprintf(buf, sizeof(buf),
                "synth: wrote %d of %d frames%s in %.1f s (%.1f frames/s; ground truth %.2f s, render %.2f s, "
                "dressing %.2f s, PNG encode+write %.2f s summed over threads)",
                frames_written, frames_total, skipped, seconds, seconds > 0 ? frames_written / seconds : 0.0,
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
  if (options.resume && options.force) {
    throw InputError("--resume: not with --force (--force starts the sequence over, --resume continues a killed run)");
  }
  const Scenario seq = sequence_scenario(scenario, out);
  SynthSummary summary;
  summary.frames_total = scenario.motion.frames;
  summary.manifest = manifest_path(out, options.shard_index, options.shard_count);
  const int frames_in_shard = shard_frame_count(scenario.motion.frames, options.shard_index, options.shard_count);
  bool clear_previous = false;
  if (options.resume) {
    if (check_resumable(scenario, seq, options).status == ManifestStatus::kComplete) {
      summary.already_complete = true;
      summary.frames_skipped = frames_in_shard;
      summary.seconds = seconds_since(t_start);
      return summary;
    }
  } else if (fs::exists(out) && !is_directory_empty(out)) {
    bool same_sequence = false;
    if (options.shard_count > 1) wait_for_starting_shard(out, options.shard_count);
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
  if (options.shard_count > 1) remove_other_shard_counts(out, options.shard_count);
  if (options.resume) {
    remove_stray_temporaries(out, options.shard_index, options.shard_count);
  } else {
    // The first file written: until the complete manifest replaces it, the
    // directory says it is unfinished (track and eval refuse it).
    SequenceManifest in_progress;
    in_progress.status = ManifestStatus::kInProgress;
    in_progress.frames_total = scenario.motion.frames;
    in_progress.shard_index = options.shard_index;
    in_progress.shard_count = options.shard_count;
    in_progress.frames_in_shard = frames_in_shard;
    write_manifest(in_progress, out);
  }
  // Written again on --resume: the same bytes, and present even when the
  // killed run did not get to them.
  copy_mesh_files(scenario, seq, out);
  save_scenario(seq, out / "scenario.json");
  write_calib_yaml(calibration, out / "calib.yaml");
  StateFile init = make_state_file(scenario.mechanism);
  init.frames = {gt.frames.front()};
  write_state_file(init, out / "init.json");
  write_state_file(gt, out / "gt.json");

  const int num_cameras = static_cast<int>(scenario.cameras.size());
  for (int c = 0; c < num_cameras; ++c) {
    fs::create_directories(out / image_folder_name(ImageKind::kColour, c));
    fs::create_directories(out / image_folder_name(ImageKind::kMask, c));
    if (scenario.cameras[static_cast<std::size_t>(c)].depth.enabled)
      fs::create_directories(out / image_folder_name(ImageKind::kDepth, c));
  }

  int done = 0;
  for (int f = options.shard_index; f < scenario.motion.frames; f += options.shard_count) {
    if (options.resume) {
      // Every file is renamed into place whole: one under its final name is complete.
      const std::vector<FrameFile> files = frame_files(scenario, f);
      if (std::all_of(files.begin(), files.end(), [&](const FrameFile& file) { return fs::exists(out / file.path); })) {
        ++summary.frames_skipped;
        ++done;
        if (progress) progress({done, frames_in_shard, seconds_since(t_start)});
        continue;
      }
    }
    const std::vector<CameraImages> images = scene.render(f, gt.frames[static_cast<std::size_t>(f)].T_world_link);
    for (const FrameFile& file : frame_files(scenario, f)) {
      const CameraImages& im = images[file.camera];
      pool.submit(out / file.path, file.image == FrameFile::kColor ? im.color : file.image == FrameFile::kMask ? im.mask : im.depth,
                  file.image == FrameFile::kMask ? PngEncoding::kDefault : options.colour_depth_encoding);
    }
    ++done;
    if (progress) progress({done, frames_in_shard, seconds_since(t_start)});
  }
  pool.finish();
  write_manifest(complete_manifest(scenario, seq, options), out);
  summary.frames_written = done - summary.frames_skipped;
  summary.render_seconds = scene.render_seconds();
  summary.dressing_seconds = scene.dressing_seconds();
  summary.encode_seconds = pool.busy_seconds();
  summary.seconds = seconds_since(t_start);
  return summary;
}

}  // namespace lct::synth
