#pragma once
/// The dataset spec ("lctrack-dataset-spec/1", docs/dataset.md): the
/// scenarios, seeds, dressing variations, frames and shards of a synthetic
/// dataset, which `lctrack dataset plan` expands into independent `lctrack
/// synth` jobs (one per scenario x variation x seed x shard).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/input_limits.hpp"

namespace lct {

inline constexpr const char* kDatasetSpecFormat = "lctrack-dataset-spec/1";

/// The synth flags of a variation ("synth_args"): each set value becomes
/// one `lctrack synth` flag; an unset one keeps the scenario's own value.
struct DatasetSynthArgs {
  std::optional<std::string> background;  ///< --background plain|clutter
  std::optional<int> distractors;         ///< --distractors
  std::optional<bool> occluder;           ///< --occluder on|off
  std::optional<double> noise;            ///< --noise
  std::optional<double> blur;             ///< --blur
  std::optional<std::vector<double>> distortion;  ///< --distortion k1,k2,...
  std::optional<int> width, height;       ///< --size WxH
  bool depth = false;                     ///< --depth

  /// The flags in a fixed order (background, distractors, occluder, noise,
  /// blur, distortion, size, depth), each flag and its value a separate
  /// argument; numbers written so that they read back exactly.
  std::vector<std::string> flags() const;
};

struct DatasetScenario {
  std::filesystem::path file;  ///< the scenario file, resolved against the spec's folder
  std::string preset;          ///< "" for none
  std::string name;            ///< in sequence names: "name", else the preset, else the file's folder
  std::optional<int> frames;   ///< overrides the spec's "frames"
  std::string json_path;       ///< "scenarios[i]", for messages
};

struct DatasetVariation {
  std::string name;
  DatasetSynthArgs args;
  std::string json_path;  ///< "variations[i]"
};

struct DatasetSpec {
  std::string file;  ///< the spec file as given, first in every message
  std::string name;  ///< "name", else the file's stem
  std::vector<DatasetScenario> scenarios;
  std::vector<std::int64_t> seeds;
  std::vector<DatasetVariation> variations;
  std::optional<int> frames;  ///< unset: each scenario's own motion.frames
  int shards = 1;             ///< each sequence split into `shards` jobs (synth --shard I/N)
  int threads = 1;            ///< synth --threads of each job (0: one per core of the node)
  std::vector<std::string> warnings;  ///< unknown keys, "<file>: <path>: unknown key (ignored)"

  /// scenarios x variations x seeds x shards.
  long long job_count() const;
};

/// Reads and validates a spec: format, types, ranges (the synth flags'
/// own limits), unique names of the characters [A-Za-z0-9._-], unique
/// seeds, and at most limits::kMaxDatasetJobs jobs. Every error throws
/// InputError "<file>: <json path>: <expected>". The scenario files are not
/// read here (the planner loads each with its preset and flags, as synth
/// would).
DatasetSpec read_dataset_spec(const std::filesystem::path& path);

}  // namespace lct

namespace lct {

inline constexpr const char* kDatasetPlanFormat = "lctrack-dataset-plan/1";

/// One job of a plan: shard I of N of one sequence, run by `argv` (an
/// `lctrack synth` command line, argv[0] the binary).
struct DatasetJob {
  int id = 0;
  std::string sequence;  ///< the sequence directory, relative to the plan's directory ("seqs/NAME")
  int shard_index = 0;
  int shard_count = 1;
  std::vector<std::string> argv;
};

/// DIR/plan.json of `lctrack dataset plan`: what `dataset status` reads.
struct DatasetPlan {
  std::string name;      ///< the spec's name
  std::string spec;      ///< the spec file, absolute
  std::string lctrack;   ///< the binary in every command
  std::vector<DatasetJob> jobs;  ///< ids 0..N-1 in order
};

/// plan.json's text (the same plan gives the same bytes).
std::string dataset_plan_text(const DatasetPlan& plan);

/// Reads and validates DIR/plan.json: format, ids 0..N-1 in order, shards
/// 0 <= I < N, sequence paths relative and inside DIR, argv non-empty
/// strings. Throws InputError "<file>: <json path>: <expected>".
DatasetPlan read_dataset_plan(const std::filesystem::path& path);

}  // namespace lct
