#pragma once
/// `lctrack synth`: evaluates a scenario's motion law into ground-truth
/// states, renders and dresses every camera, and writes the sequence
/// directory of the contract (DESIGN.md): scenario.json, calib.yaml,
/// init.json, gt.json, camN/ and maskN/ PNGs, and depthN/ for a camera with
/// depth (docs/sequence.md), marked by manifest.json (in progress from the
/// first write, complete after the last; scenarios/sequence_manifest.hpp).
/// Streams: memory stays flat in the number of frames; PNGs are encoded on a
/// pool of threads.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/scenario.hpp"
#include "synth/png_encoding.hpp"

namespace lct::synth {

/// Command-line overrides of a scenario (unset: the scenario's own value).
struct SynthOverrides {
  std::optional<int> frames;
  std::optional<int> width, height;  ///< pixels; K is scaled with the image
  std::optional<std::uint64_t> seed;
  std::optional<Background> background;
  std::optional<int> distractors;
  std::optional<bool> occluder;
  std::optional<double> noise_sigma;
  std::optional<double> blur_sigma_px;
  std::optional<std::vector<double>> distortion;  ///< applied to every camera
  /// true: depth images for every camera, with its scenario's depth settings
  /// (the defaults where it has none); false: for none.
  std::optional<bool> depth;
};

/// Applies overrides to a loaded scenario, validating them (InputError naming
/// the flag and what was expected).
void apply_overrides(Scenario& scenario, const SynthOverrides& overrides);

struct SynthOptions {
  std::filesystem::path out;
  int shard_index = 0;  ///< this process writes frames f with f % shard_count == shard_index
  int shard_count = 1;
  bool force = false;   ///< write into a non-empty directory
  /// Continue a killed run of this shard: the directory's in-progress
  /// manifest and scenario.json must be this run's; frames whose files all
  /// exist are kept, the rest rendered (the result is byte-identical to an
  /// uninterrupted run). Not with force.
  bool resume = false;
  int threads = 0;      ///< encoder threads; 0 = number of cores
  /// The deflate of the colour and depth PNGs (the masks always keep the
  /// default, which suits their long runs). Lossless either way.
  PngEncoding colour_depth_encoding = PngEncoding::kDefault;
};

struct SynthProgress {
  int frames_done = 0;
  int frames_total = 0;
  double seconds = 0.0;
};

struct SynthSummary {
  int frames_written = 0;   ///< rendered and written by this run
  int frames_skipped = 0;   ///< --resume: already present, kept as they were
  /// --resume of a shard whose manifest says complete: nothing was written.
  bool already_complete = false;
  std::filesystem::path manifest;  ///< the shard's manifest
  int frames_total = 0;  ///< frames of the whole sequence
  double seconds = 0.0;
  double ground_truth_seconds = 0.0;
  double render_seconds = 0.0;    ///< GL rendering (all cameras)
  double dressing_seconds = 0.0;  ///< noise, distortion, mask extraction
  double encode_seconds = 0.0;    ///< PNG encoding + writing, summed over encoder threads
  std::string one_line() const;
};

/// Writes the sequence (or this shard of it). Throws InputError for an
/// unusable output directory (non-empty without --force, or holding another
/// scenario's shards; with resume: without this shard's manifest, or holding
/// another scenario) and for scenarios that cannot be rendered.
SynthSummary synthesize(const Scenario& scenario, const SynthOptions& options,
                        const std::function<void(const SynthProgress&)>& progress = {});

}  // namespace lct::synth
