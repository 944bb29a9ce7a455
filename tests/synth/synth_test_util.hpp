#pragma once
/// Helpers of the synth tests that compare two runs' outputs (shards
/// against one run, depth on against off): byte-level views of written
/// files, and a sequence written in shards.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "scenarios/sequence_manifest.hpp"
#include "synth/synthesizer.hpp"

namespace lct::test {

/// The seed piston scenario, the synth tests' usual input.
inline const std::filesystem::path kPistonScenario = std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios/piston/scenario.json";

/// A path `LCTRACK_TEST_TMP/folder/name`, emptied (not created: synth makes it).
inline std::filesystem::path scratch(const std::string& folder, const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(LCTRACK_TEST_TMP) / folder / name;
  std::filesystem::remove_all(p);
  return p;
}

/// The whole file's bytes.
inline std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Every regular file below `dir`, relative path → bytes.
inline std::map<std::string, std::string> tree(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[std::filesystem::relative(e.path(), dir).string()] = bytes_of(e.path());
  return out;
}

/// tree() without the manifests: a run in shards writes one per shard
/// (manifest.shard-I-of-N.json), a single run manifest.json; every other
/// file is the same.
inline std::map<std::string, std::string> tree_without_manifests(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out = tree(dir);
  std::erase_if(out, [](const auto& file) { return file.first.find('/') == std::string::npos && is_manifest_name(file.first); });
  return out;
}

/// Writes `scenario` into `out` as `count` shards, one synthesize() each,
/// in order; returns the frames each shard wrote.
inline std::vector<int> synthesize_in_shards(const Scenario& scenario, const std::filesystem::path& out, int count) {
  std::vector<int> written;
  for (int i = 0; i < count; ++i) {
    synth::SynthOptions shard;
    shard.out = out;
    shard.shard_index = i;
    shard.shard_count = count;
    written.push_back(synth::synthesize(scenario, shard).frames_written);
  }
  return written;
}

}  // namespace lct::test
