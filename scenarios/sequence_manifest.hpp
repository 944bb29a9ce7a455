#pragma once
/// The completeness marker of a synthesised sequence ("lctrack-manifest/1",
/// docs/sequence.md): synth writes DIR/manifest.json (DIR/manifest.shard-I-of-N.json
/// for shard I of N > 1) as "in_progress" before any other file and as
/// "complete", listing every file it wrote with its size, after the last
/// one. track and eval refuse a sequence whose manifests say it is
/// unfinished or whose files disagree with them (check_sequence_complete);
/// a directory without any manifest (a real recording, an older sequence)
/// is accepted as before.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace lct {

inline constexpr const char* kManifestFormat = "lctrack-manifest/1";

/// The manifest's keys and status values, one list for write_manifest and
/// read_manifest.
namespace manifest_keys {
inline constexpr const char* kFormat = "format";
inline constexpr const char* kStatus = "status";
inline constexpr const char* kFramesTotal = "frames_total";  ///< frames of the whole sequence
inline constexpr const char* kShard = "shard";               ///< {"index": I, "count": N}
inline constexpr const char* kShardIndex = "index";
inline constexpr const char* kShardCount = "count";
inline constexpr const char* kFramesInShard = "frames_in_shard";
inline constexpr const char* kFiles = "files";  ///< [{"path": relative with '/', "bytes": size}]
inline constexpr const char* kFilePath = "path";
inline constexpr const char* kFileBytes = "bytes";
inline constexpr const char* kInProgress = "in_progress";  ///< values of "status"
inline constexpr const char* kComplete = "complete";
}  // namespace manifest_keys

enum class ManifestStatus { kInProgress, kComplete };

struct ManifestFile {
  std::string path;         ///< relative to the sequence directory, '/'-separated
  std::uintmax_t bytes = 0;
};

struct SequenceManifest {
  ManifestStatus status = ManifestStatus::kInProgress;
  int frames_total = 0;
  int shard_index = 0;  ///< this shard writes frames f with f % shard_count == shard_index
  int shard_count = 1;
  int frames_in_shard = 0;
  std::vector<ManifestFile> files;  ///< every file the shard wrote (complete); may be empty in progress
};

/// DIR/manifest.json for shard_count 1, else DIR/manifest.shard-I-of-N.json.
std::filesystem::path manifest_path(const std::filesystem::path& dir, int shard_index, int shard_count);

/// The number of frames f in [0, frames_total) with f % shard_count == shard_index.
int shard_frame_count(int frames_total, int shard_index, int shard_count);

/// True for "manifest.json" and every "manifest.<anything>.json" (a
/// name a reader must understand, or refuse).
bool is_manifest_name(const std::string& filename);

/// Writes the manifest of its shard into dir (manifest_path; temporary name,
/// then rename).
void write_manifest(const SequenceManifest& manifest, const std::filesystem::path& dir);

/// Reads and validates a manifest: format, status, counts in range, the
/// shard 0 <= index < count, frames_in_shard matching them, file paths
/// relative and inside the directory. Throws InputError naming the file and
/// the JSON path.
SequenceManifest read_manifest(const std::filesystem::path& path);

struct SequenceCompleteness {
  bool marked = false;   ///< false: no manifest at all (accepted as before)
  int manifests = 0;     ///< manifests read (the shard count when marked)
  int frames_total = 0;  ///< when marked
};

/// Checks the manifests of a sequence directory with stat calls only (no
/// file is opened but the manifests). Throws InputError naming the
/// directory or manifest and what is missing: a malformed manifest or name,
/// one still in progress (with the frames present, counted in cam0/),
/// manifests of different shard counts or sequence lengths, a shard without
/// its manifest, frames 0..frames_total-1 not all listed for every image
/// folder, a listed file missing or of another size.
SequenceCompleteness check_sequence_complete(const std::filesystem::path& dir);

}  // namespace lct
