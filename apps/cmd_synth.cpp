/// `lctrack synth`: render a ground-truth stereo sequence of a scenario.

#include <charconv>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/progress_line.hpp"
#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/scenario.hpp"
#include "synth/synthesizer.hpp"

namespace lct::app {
namespace {

struct SynthArgs {
  std::string scenario, out, preset, size, background, occluder, distortion, shard, png_compression;
  int frames = 0;
  long long seed = -1;
  int distractors = -1;
  double noise = -1.0;
  double blur = -1.0;
  bool force = false;
  bool resume = false;
  bool depth = false;
  int threads = 0;
};

std::vector<double> parse_numbers(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(flag + ": expected comma-separated numbers, got '" + text + "'");
    }
  }
  return out;
}

/// "A<sep>B" with A and B decimal ints; false for anything else, including a
/// number out of int's range (where sscanf's %d would be undefined).
bool parse_int_pair(const std::string& text, const char* seps, int* a, int* b) {
  const std::size_t at = text.find_first_of(seps);
  if (at == std::string::npos) return false;
  const auto whole = [](const char* first, const char* last, int* out) {
    const auto [end, ec] = std::from_chars(first, last, *out);
    return ec == std::errc() && end == last && first != last;
  };
  return whole(text.data(), text.data() + at, a) && whole(text.data() + at + 1, text.data() + text.size(), b);
}

synth::SynthOverrides overrides_from(const SynthArgs& a, CLI::App& sub) {
  synth::SynthOverrides o;
  if (sub.count("--frames")) o.frames = a.frames;
  if (!a.size.empty()) {
    int w = 0, h = 0;
    if (!parse_int_pair(a.size, "xX", &w, &h)) {
      throw InputError("--size: expected WIDTHxHEIGHT in pixels (e.g. 640x480), got '" + a.size + "'");
    }
    o.width = w;
    o.height = h;
  }
  if (sub.count("--seed")) o.seed = static_cast<std::uint64_t>(a.seed);
  if (!a.background.empty()) {
    o.background = background_from_name(a.background);
    if (!o.background) throw InputError("--background: expected plain or clutter, got '" + a.background + "'");
  }
  if (sub.count("--distractors")) o.distractors = a.distractors;
  if (!a.occluder.empty()) {
    if (a.occluder != "on" && a.occluder != "off") throw InputError("--occluder: expected on or off, got '" + a.occluder + "'");
    o.occluder = a.occluder == "on";
  }
  if (sub.count("--noise")) o.noise_sigma = a.noise;
  if (sub.count("--blur")) o.blur_sigma_px = a.blur;
  if (!a.distortion.empty()) o.distortion = parse_numbers("--distortion", a.distortion);
  if (a.depth) o.depth = true;
  return o;
}

std::function<int()> setup(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* sub = app.add_subcommand("synth", "Render a stereo image sequence of a scenario with exact ground truth");
  sub->add_option("--scenario", args->scenario, "Scenario file (scenarios/NAME/scenario.json)")->required();
  sub->add_option("--out", args->out, "Output sequence directory")->required();
  sub->add_option("--preset", args->preset, "Named preset of the scenario (e.g. piston, pantograph-free)");
  sub->add_option("--frames", args->frames, "Number of frames (>= 1)");
  sub->add_option("--size", args->size, "Image size WxH in pixels (K is scaled with it)");
  sub->add_option("--seed", args->seed, "Seed of every random choice of the scene (>= 0)");
  sub->add_option("--background", args->background, "plain or clutter");
  sub->add_option("--distractors", args->distractors, "Number of moving distractor arms (>= 0)");
  sub->add_option("--occluder", args->occluder, "on or off: a hand passing in front");
  sub->add_option("--noise", args->noise, "Gaussian pixel noise sigma, grey levels (>= 0)");
  sub->add_option("--blur", args->blur, "Gaussian blur sigma of the colour images, pixels (>= 0)");
  sub->add_option("--distortion", args->distortion, "Lens distortion k1,k2,p1,p2[,k3...] for every camera");
  sub->add_flag("--depth", args->depth,
                "Also write depth images depthN/ for every camera: uint16 PNG, value x depth_scale_mm_N (calib.yaml) = Z in mm, "
                "0 = no measurement, registered to camN/; the scenario's cameras[*].depth settings, else the defaults "
                "(docs/sequence.md)");
  sub->add_option("--shard", args->shard, "I/N: write every N-th frame starting at I");
  sub->add_option("--threads", args->threads, "PNG encoder threads (default: number of cores)");
  sub->add_option("--png-compression", args->png_compression,
                  "default or huffman: the deflate of the colour and depth PNGs (masks keep the default). huffman (Huffman-only, "
                  "no LZ matching) decodes to the same pixels for less encoder CPU on noisy images, at about the same size "
                  "(BENCHMARKS.md); the files differ from the default's");
  CLI::Option* force = sub->add_flag("--force", args->force, "Write into a non-empty directory (clears an earlier sequence)");
  sub->add_flag("--resume", args->resume,
                "Continue a killed run of this --out (and --shard) with the same scenario and flags: keeps the frames "
                "already written, renders the rest, marks the sequence complete (docs/sequence.md); not with --force")
      ->excludes(force);
  return [args, sub]() {
    if (sub->count("--seed") && args->seed < 0) throw InputError("--seed: expected a number >= 0");
    Scenario scenario = load_scenario(args->scenario, args->preset);
    synth::apply_overrides(scenario, overrides_from(*args, *sub));  // may add warnings
    for (const std::string& w : scenario.warnings) std::cerr << "lctrack synth: warning: " << w << "\n";
    synth::SynthOptions options;
    options.out = args->out;
    options.force = args->force;
    options.resume = args->resume;
    options.threads = args->threads;
    if (!args->png_compression.empty()) {
      if (args->png_compression == "huffman") {
        options.colour_depth_encoding = synth::PngEncoding::kHuffmanOnly;
      } else if (args->png_compression != "default") {
        throw InputError("--png-compression: expected default or huffman, got '" + args->png_compression + "'");
      }
    }
    if (!args->shard.empty()) {
      int i = -1, n = -1;
      if (!parse_int_pair(args->shard, "/", &i, &n) || n < 1 || i < 0 || i >= n) {
        throw InputError("--shard: expected I/N with 0 <= I < N, got '" + args->shard + "'");
      }
      options.shard_index = i;
      options.shard_count = n;
    }
    if (args->threads < 0 || args->threads > limits::kMaxThreads) {
      throw InputError("--threads: expected 0 (one per core) .. " + std::to_string(limits::kMaxThreads) + ", got " +
                       std::to_string(args->threads));
    }
    ProgressLine line;
    auto progress = [&line](const synth::SynthProgress& p) {
      const double fps = p.seconds > 0 ? p.frames_done / p.seconds : 0.0;
      const double left = fps > 0 ? (p.frames_total - p.frames_done) / fps : 0.0;
      line.show("synth: %d/%d frames, %.1f frames/s, %.0f s left", p.frames_done, p.frames_total, fps, left);
    };
    const synth::SynthSummary summary = synth::synthesize(scenario, options, progress);
    line.finish();
    std::cout << summary.one_line() << "\n";
    return kExitOk;
  };
}

}  // namespace

LCTRACK_REGISTER_COMMAND("synth", setup);

}  // namespace lct::app
